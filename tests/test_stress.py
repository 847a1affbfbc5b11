"""The stability stress map (geldp.study.stress): the run list of its blocks and the class of
each outcome."""

from geldp.study import stress as B


def test_stress_runs_cartesian_product_and_ids():
    runs = B.stress_runs({
        "a": {"case": "s1_1M", "axes": {"acid_fraction": [0.006, 0.06], "n_gel": [20, 32]}},
        "b": {"case": "s2_R1.00", "set": {"nu_dp_mode": "constant"}, "axes": {"rtol": [1e-3]}},
    })
    assert len(runs) == 5
    r = runs["a__acid_fraction=0.06__n_gel=20"]
    assert r["case"] == "s1_1M" and r["options"] == {"acid_fraction": 0.06, "n_gel": 20}
    assert runs["b__rtol=0.001"]["options"] == {"nu_dp_mode": "constant", "rtol": 1e-3}
    assert B.option_sets({"n_gel": 20, "check_parabolicity": False, "rtol": 1e-3}) == [
        "check_parabolicity=false", "n_gel=20", "rtol=0.001"]


def test_classify():
    assert B.classify({"status": "ok"})["class"] == "ok"
    c = B.classify({"status": "failed", "category": "ill-posed", "cause": "parabolicity", "t_fail": 0.07,
                    "reason": "loss of parabolicity at t = 0.07: ...\nmore"})
    assert c == {"class": "ill-posed", "known": True, "cause": "parabolicity", "t_fail": 0.07,
                 "evidence": "loss of parabolicity at t = 0.07: ..."}
    assert not B.classify({"status": "failed", "category": "weird"})["known"]
    assert set(B.CLASSES[1:]) == {"ill-posed", "step-size collapse", "unphysical state", "out of time"}


def test_engine_failure_classes_are_the_map_classes():
    from geldp.engine.solver import FAILURE_CLASSES

    assert set(FAILURE_CLASSES.values()) <= set(B.CLASSES)
