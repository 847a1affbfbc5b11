"""Configuration text that could become markup or a path, and study settings the engine
would refuse mid-run: each is refused by the one configuration check, in one line, before
any job (geldp.pipeline.validation; workflow/schemas/config.schema.yaml)."""

import copy

import pytest
import wfutil

from geldp.pipeline.validation import ConfigError, check_config

SCHEMA = wfutil.ROOT / "workflow" / "schemas" / "config.schema.yaml"
BASE = wfutil.base_config()


def _refusal(mutate) -> str:
    cfg = copy.deepcopy(BASE)
    mutate(cfg)
    with pytest.raises(ConfigError) as err:
        check_config(cfg, SCHEMA)
    text = str(err.value)
    assert "\n" not in text and text.startswith("config ")
    return text


MARKUP_LABELS = [
    "<img src=x onerror=alert(1)>",                          # HTML in headline.html's title and body
    "calibrated\n\n.. raw:: html\n\n   <script>alert(1)</script>",  # an RST directive in the report
    r"$\frac{1$",                                             # mathtext that matplotlib cannot parse
    "trailing newline\n",
    "right-to-left \u202e override",
    "x" * 121,
    "{% endraw %}{{ 7 * 7 }}",                                # Jinja2 in a report caption
]


@pytest.mark.parametrize("label", MARKUP_LABELS, ids=range(len(MARKUP_LABELS)))
def test_a_reading_label_is_one_line_of_plain_text(label):
    text = _refusal(lambda c: c["reading_options"]["physical"].update(label=label))
    assert text.startswith("config reading_options.physical.label:") and "one line" in text


@pytest.mark.parametrize("name", ["../evil", "Physical", "a-b", "x" * 33, ""])
def test_a_reading_name_becomes_a_folder_only_when_safe(name):
    def define(c):
        c["reading_options"][name] = {"label": "x"}
        c["readings"] = [name]

    text = _refusal(define)
    assert text.startswith("config reading") and "lower-case letters" in text, text


def test_a_reading_must_be_defined():
    text = _refusal(lambda c: c.update(readings=["physical", "mine"]))
    assert text.startswith("config readings: 'mine' is not defined in reading_options"), text


def test_a_reading_option_is_resolved_by_the_engine():
    text = _refusal(lambda c: c["reading_options"]["calibrated"]["case_overrides"].update({"s1_1M": {"n_gel": 2}}))
    assert text.startswith("config reading_options.calibrated.case_overrides.s1_1M") and "n_gel" in text, text


def test_the_shipped_labels_pass():
    cfg = copy.deepcopy(BASE)
    labels = {name: opts.get("label") for name, opts in cfg["reading_options"].items()}
    assert labels and all(labels.values()), labels  # every shipped reading has its label ...
    assert check_config(cfg, SCHEMA) is None  # ... and the configuration is accepted as it is
    assert {name: opts.get("label") for name, opts in cfg["reading_options"].items()} == labels  # unchanged


@pytest.mark.parametrize("name", ["../../../../evil", "a/b", ".hidden", "-x", "", "x" * 65])
def test_names_that_become_paths_are_safe(name):
    def stress(c):
        c["stress"]["blocks"] = {name: {"case": "s1_1M", "axes": {"n_gel": [20]}}}

    def scan(c):
        c["sensitivity"]["scans"] = {name: dict(c["sensitivity"]["scans"]["mixing"])}

    for mutate, key in ((stress, "stress.blocks"), (scan, "sensitivity.scans")):
        text = _refusal(mutate)
        assert text.startswith(f"config {key}") and "letters, digits" in text, text


# settings that reached the engine only at job time, with a stack trace mid-run
STUDY_SETTINGS = [
    ("bench-grid", lambda c: c["benchmark"].update(n_gel=[5000]), "n_gel=5000"),
    ("bench-reference-rtol", lambda c: c["benchmark"]["reference"].update(rtol=1e-20), "rtol=1e-20"),
    ("bench-budget", lambda c: c["benchmark"].update(max_wall_time=1e8), "max_wall_time"),
    ("scaling-grid", lambda c: c["benchmark"]["scaling"].update(n_gel=[16, 100000]), "n_gel=100000"),
    ("explicit-step", lambda c: c["benchmark"]["explicit"].update(dt_start=5), "explicit"),
    ("explicit-order", lambda c: c["benchmark"]["explicit"].update(dt_min=1e-3, dt_start=1e-4), "dt_min"),
    ("stress-budget", lambda c: c["stress"].update(max_wall_time=1e8), "max_wall_time"),
    # a GCI needs three grids refined by one ratio; every ratio is to CVODE
    ("gci-two-grids", lambda c: c["benchmark"]["gci"].update(n_gel=[64, 128]), "at least 3 entries"),
    ("gci-ratio", lambda c: c["benchmark"]["gci"].update(n_gel=[64, 128, 512]), "one ratio"),
    ("baseline-solver", lambda c: c["benchmark"].update(solvers=["scipy_bdf", "cvode"]), "cvode first"),
    # a list entry twice: two runs of one name (found by tools/pipeline_census.py)
    ("scaling-solver-twice", lambda c: c["benchmark"]["scaling"].update(solvers=["cvode", "cvode"]), "repeats an entry"),
    ("stress-value-twice", lambda c: c["stress"]["blocks"]["s1"]["axes"].update(n_gel=[20, 20.0]), "repeats an entry"),
]


@pytest.mark.parametrize("mutate,needle", [s[1:] for s in STUDY_SETTINGS], ids=[s[0] for s in STUDY_SETTINGS])
def test_study_settings_are_resolved_by_the_engine_before_any_job(mutate, needle):
    assert needle in _refusal(mutate)


def test_a_refused_setting_stops_snakemake_before_any_job(tmp_path):
    d = wfutil.copy_workflow(tmp_path / "wf")
    (d / "bad.yaml").write_text("benchmark: {n_gel: [5000]}\n")
    proc = wfutil.smk(d, "-n", "--configfile", str(d / "bad.yaml"), check=False, process=True)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out
    assert [line for line in out.splitlines() if line.startswith("config benchmark")], out
    assert not (d / "results").exists()
