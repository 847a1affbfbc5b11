# Configuration check, before anything else is planned or run (included right after
# `configfile:`). The schema file gives keys, types and ranges; geldp.validation fills in
# the engine options (from geldp.parameters.OPTIONS) and case names (geldp.cases.CASES)
# and resolves every option set with the engine. The first problem stops the workflow
# with one line naming the key and what is allowed, e.g.
#   config overrides.xi_copper: -1 is out of range (allowed: > 0.0)
import sys as _sys
from pathlib import Path as _Path

from geldp.validation import ConfigError, check_config, check_yaml_file

try:
    for _file in workflow.configfiles:  # duplicate keys, a top level that is not a mapping
        check_yaml_file(_file)
    check_config(config, _Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml")
except ConfigError as _err:
    _sys.exit(str(_err))
