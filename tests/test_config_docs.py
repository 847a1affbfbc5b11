"""docs/config.md is the table of every configuration key, generated from the schema: it is
current (a key added to the schema without regenerating it fails here)."""

import wfutil

from geldp.pipeline.config_schema import markdown_table


def test_the_key_table_is_the_schema_s():
    shipped = (wfutil.ROOT / "docs" / "config.md").read_text()
    assert shipped == markdown_table(), "regenerate: python -m geldp.pipeline.config_schema --markdown > docs/config.md"


def test_every_top_level_key_has_a_row():
    import yaml

    table = markdown_table()
    for key in yaml.safe_load((wfutil.ROOT / "config" / "config.yaml").read_text()):
        assert f"| `{key}` |" in table, key
