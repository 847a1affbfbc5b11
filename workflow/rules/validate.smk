# The one configuration check, before anything else is planned or run (included right after
# `configfile:`): geldp.pipeline.validation reads every config file strictly (duplicate keys),
# rejects NaN/inf, checks the schema (workflow/schemas/config.schema.yaml, with the engine
# options, cases, readings and scan targets filled in from their registries), fills in the
# schema's defaults, and resolves every option set the pipeline and its studies will pass
# with the engine. The first problem stops the workflow with one line, e.g.
#   config overrides.xi_copper: -1 is out of range (allowed: > 0.0)
import sys as _sys
from pathlib import Path

from geldp.pipeline.validation import ConfigError, check_workflow_config

try:
    check_workflow_config(
        config, workflow.configfiles, Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"
    )
except ConfigError as _err:
    _sys.exit(str(_err))
