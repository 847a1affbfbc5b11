$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the geldp reproduction pipeline (config/config.yaml)
type: object
additionalProperties: false
definitions:
  option_values:
    # Placeholder: geldp.pipeline.validation (workflow/rules/validate.smk) replaces it, before any job,
    # with one property per engine option generated from geldp.parameters.OPTIONS (type,
    # range, allowed values; no other keys), so the ranges live only in the engine.
    # `python -m geldp.pipeline.validation --schema` prints the generated schema.
    description: geldp option overrides (keys from `geldp options`; ranges from the engine)
    type: object
    additionalProperties:
      type: [string, number, boolean]
  case_name:
    # Placeholder: replaced by an enum of geldp.cases.CASES (`geldp cases --all`).
    type: string
  option_name:
    # Placeholder: replaced by an enum of the engine options (geldp.parameters.OPTIONS).
    type: string
  profile_name:
    # Placeholder: replaced by an enum of geldp.parameters.PROFILE_NAMES.
    type: string
  reading_name:
    # Placeholder: replaced by an enum of the fidelity study's readings (geldp.sensitivity.READINGS).
    type: string
  reading_combination:
    # Placeholder: replaced by a pattern of fidelity reading names joined by "+" (geldp.study.fidelity.READINGS).
    type: string
  scan_target:
    # Placeholder: replaced by an enum of the scan targets (geldp.sensitivity.SCAN_METRICS, SCAN_RATIOS).
    type: string
  window:
    # Placeholder: replaced by the range of the engine option t_end.
    type: number
    exclusiveMinimum: 0
  label:
    # text that lands in HTML, reStructuredText and matplotlib: escaped there too, and
    # restricted here to one line without markup characters or invisible formatting
    # (the lookahead: Python's $ also matches before a final newline)
    type: string
    maxLength: 120
    pattern: "^(?![\\s\\S]*[\\x00-\\x1f])[^\\x00-\\x1f\\x7f<>`*\\\\$\\u200b-\\u200f\\u2028-\\u202e\\u2066-\\u2069]*$"
    x-allowed: >-
      one line of at most 120 characters, without control or invisible formatting characters
      and without < > ` * \ $
  safe_name:
    # a name that becomes part of a file name (results/<study>/<name>...)
    type: string
    maxLength: 64
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"
    x-allowed: >-
      1-64 characters: letters, digits and _ . + - (not starting with a dot or a sign; no / or spaces)
  case_list:
    type: array
    items: {$ref: "#/definitions/case_name"}
    minItems: 1
  figure:
    type: object
    additionalProperties: false
    properties:
      cases: {$ref: "#/definitions/case_list"}
    required: [cases]
  job_resources:
    type: object
    additionalProperties: false
    properties:
      runtime: {type: integer, minimum: 1, maximum: 100000}
      mem_mb: {type: integer, minimum: 1, maximum: 10000000}
    required: [runtime, mem_mb]
  times:
    type: array
    items: {type: number, minimum: 0, maximum: 1.0e+6}
    minItems: 1
properties:
  track_engine_sources:
    description: re-run simulations when an engine source file (src/geldp/*.py) is newer than their results
    type: boolean
    default: true
  run_label:
    description: >-
      a label that the headline table, the report and the figure titles show (empty: none).
      config/calibrated.yaml sets it: that run is fitted to the paper's numbers, not the
      physical reading. It is shown as text wherever it lands, and restricted to one line
      of plain text
    $ref: "#/definitions/label"
    default: ""
  failed_runs:
    description: >-
      what a simulation that fails (engine exit 3: ill-posed, step-size collapse, unphysical
      state, out of time) does. marker: the case is recorded as failed and the pipeline goes
      on (reported as not computed). fail: its check_simulation job fails, naming the case,
      the time and the cause (with --keep-going the rest still finishes and is reported)
    enum: [marker, fail]
    default: marker
  cluster:
    description: cluster execution (profiles/slurm, docs/cluster.md)
    type: object
    additionalProperties: false
    default: {}
    properties:
      simulation_jobs:
        description: one job per case, or one per family of cases shown together (cluster runs)
        enum: [case, family]
        default: case
      resources:
        description: per job kind, the runtime (minutes) and mem_mb each job asks for
        type: object
        additionalProperties: false
        default: {}
        properties:
          simulate: {$ref: "#/definitions/job_resources", default: {runtime: 15, mem_mb: 2000}}
          check: {$ref: "#/definitions/job_resources", default: {runtime: 5, mem_mb: 1000}}
          figure: {$ref: "#/definitions/job_resources", default: {runtime: 10, mem_mb: 3000}}
          table: {$ref: "#/definitions/job_resources", default: {runtime: 15, mem_mb: 4000}}
      guard:
        description: the SLURM run watchdog's intervals in seconds (geldp.pipeline.cluster)
        type: object
        additionalProperties: false
        default: {}
        properties:
          poll_s: {type: number, exclusiveMinimum: 0, maximum: 3600, default: 5}
          down_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 60}
          stall_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 300}
          pending_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 60}
          grace_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 240}
  overrides:
    $ref: "#/definitions/option_values"
    default: {}
  case_overrides:
    description: per-case option overrides, case name -> options
    type: object
    propertyNames: {$ref: "#/definitions/case_name"}
    additionalProperties:
      $ref: "#/definitions/option_values"
    default: {}
  figures:
    type: object
    additionalProperties: false
    properties:
      model1:
        type: object
        additionalProperties: false
        properties:
          cases: {$ref: "#/definitions/case_list"}
          profile_case: {$ref: "#/definitions/case_name"}
          profile_times: {$ref: "#/definitions/times"}
        required: [cases, profile_case, profile_times]
      ap_Phi_model1:
        type: object
        additionalProperties: false
        properties:
          cases: {$ref: "#/definitions/case_list"}
          profile_case: {$ref: "#/definitions/case_name"}
          profile_times: {$ref: "#/definitions/times"}
        required: [cases, profile_case, profile_times]
      ch2_figure1: {$ref: "#/definitions/figure"}
      app_figure2: {$ref: "#/definitions/figure"}
      ch2_figure5: {$ref: "#/definitions/figure"}
      ap_phi_varying_R: {$ref: "#/definitions/figure"}
      diffusive_force_vs_diffusiophoretic_force: {$ref: "#/definitions/figure"}
      ch2_figure3:
        type: object
        additionalProperties: false
        properties:
          cases: {$ref: "#/definitions/case_list"}
          inset_t_max: {type: number, exclusiveMinimum: 0, maximum: 1.0e+6}
        required: [cases]
    required: [model1, ap_Phi_model1, ch2_figure1, app_figure2, ch2_figure5, ap_phi_varying_R,
               diffusive_force_vs_diffusiophoretic_force, ch2_figure3]
  consumers:
    description: what each figure/table reads from the simulations (profiles, window, trajectory); see config.yaml
    type: object
    propertyNames: {$ref: "#/definitions/safe_name"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        cases:
          oneOf:
            - {type: string, pattern: "^(all|figures\\.[A-Za-z0-9_]+\\.[A-Za-z0-9_]+)$"}
            - {$ref: "#/definitions/case_list"}
        profiles:
          type: array
          items: {$ref: "#/definitions/profile_name"}
          default: []
        t_end:
          anyOf:
            - {$ref: "#/definitions/window"}
            - {type: "null"}
        trajectory: {type: boolean, default: false}
  analysis:
    type: object
    additionalProperties: false
    properties:
      release_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01}
      release_thresholds_extra:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        default: []
      profile_times: {$ref: "#/definitions/times"}
      model1_rise_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9}
    required: [release_threshold, profile_times]
  headline:
    type: object
    additionalProperties: false
    properties:
      tolerance:
        type: object
        additionalProperties: false
        properties:
          parameter: {type: number, minimum: 0}
          relative: {type: number, minimum: 0}
          approximate: {type: number, minimum: 0}
          order_log10: {type: number, minimum: 0}
        required: [parameter, relative, approximate, order_log10]
      checks:
        type: object
        additionalProperties: false
        properties:
          m2_linear_tol: {type: number, minimum: 0}
          s2a_min_r2: {type: number, minimum: 0, maximum: 1}
          s2b_max_spread: {type: number, minimum: 0}
          s2c_force_floor: {type: number, minimum: 0}
          s3b_equal_tol: {type: number, minimum: 0}
          s3b_differ_min: {type: number, minimum: 0}
        required: [m2_linear_tol, s2a_min_r2, s2b_max_spread, s2c_force_floor, s3b_equal_tol, s3b_differ_min]
    required: [tolerance, checks]
  plot:
    type: object
    additionalProperties: false
    default: {}
    properties:
      dpi: {type: integer, minimum: 30, maximum: 1200, default: 150}
  sensitivity:
    description: the fidelity study (docs/fidelity.md); readings are names from geldp.sensitivity.READINGS
    type: object
    additionalProperties: false
    properties:
      readings:
        type: array
        items: {$ref: "#/definitions/reading_name"}
        minItems: 1
      cases: {$ref: "#/definitions/case_list"}
      conservation_tol: {type: number, exclusiveMinimum: 0, default: 1.0e-6}
      limits:
        description: engine options that bound each run of the study (max_steps, max_wall_time)
        $ref: "#/definitions/option_values"
      scans:
        description: "scan name -> one-parameter scan (option: engine option or analysis.<key>)"
        type: object
        propertyNames: {$ref: "#/definitions/safe_name"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            option:
              anyOf:
                - {$ref: "#/definitions/option_name"}
                - {enum: [analysis.release_threshold]}
            values:
              type: array
              items: {type: number}
              minItems: 2
            targets:
              type: array
              items: {$ref: "#/definitions/scan_target"}
              minItems: 1
            base: {$ref: "#/definitions/reading_name", default: default}
          required: [option, values, targets]
    required: [readings]
  calibration:
    description: the joint calibration (`snakemake calibrate`, docs/calibration.md)
    type: object
    additionalProperties: false
    default: {}
    properties:
      readings:
        description: >-
          the discrete readings fitted: names of geldp.study.fidelity.READINGS, composed with "+"
          (overrides merged left to right)
        type: array
        items: {$ref: "#/definitions/reading_combination"}
        minItems: 1
        default: [default, scale_copper, inlet_flux, inlet_flux+scale_copper, scale_copper_gel]
      grid:
        description: per-scenario grids of the fit (geldp.study.calibration.GRIDS; coarse = 16/48 cells, 32/96 for Scenario 2)
        enum: [coarse, all16, default, fine]
        default: coarse
      n_profile:
        description: points of each profile spread over the box (plus two near the optimum)
        type: integer
        minimum: 2
        maximum: 20
        default: 3
      m_max_relaxed:
        description: upper bound of the mixing prefactor in the relaxed-bound fit
        type: number
        exclusiveMinimum: 0
        default: 64000
  benchmark:
    description: the work-precision and GCI study (docs/performance.md); read by workflow/rules/benchmark.smk
    type: object
    additionalProperties: false
    properties:
      cases: {$ref: "#/definitions/case_list"}
      target_error: {type: number, exclusiveMinimum: 0}
      solvers:
        type: array
        items: {enum: [cvode, scipy_bdf, scipy_bdf_dense]}
        minItems: 1
      n_gel: {type: array, items: {type: integer, minimum: 4}, minItems: 1}
      rtol: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      max_wall_time: {type: number, exclusiveMinimum: 0}
      skip_dominated: {type: boolean}
      reference:
        type: object
        additionalProperties: false
        properties:
          n_gel: {type: integer, minimum: 4}
          rtol: {type: number, exclusiveMinimum: 0}
        required: [n_gel, rtol]
      atol_ratio: {type: number, exclusiveMinimum: 0}
      dense_max_n_gel: {type: integer, minimum: 4}
      repeats: {type: integer, minimum: 1}
      explicit:
        type: object
        additionalProperties: false
        properties:
          window: {type: number, exclusiveMinimum: 0}
          dt_start: {type: number, exclusiveMinimum: 0}
          dt_min: {type: number, exclusiveMinimum: 0}
          accept: {type: number, exclusiveMinimum: 0}
        required: [window, dt_start, dt_min, accept]
      gci:
        type: object
        additionalProperties: false
        properties:
          n_gel: {type: array, items: {type: integer, minimum: 4}, minItems: 1}
          rtol: {type: number, exclusiveMinimum: 0}
        required: [n_gel, rtol]
      scaling:
        type: object
        additionalProperties: false
        properties:
          case: {$ref: "#/definitions/case_name"}
          solvers:
            type: array
            items: {enum: [cvode, scipy_bdf, scipy_bdf_dense]}
            minItems: 1
          n_gel: {type: array, items: {type: integer, minimum: 4}, minItems: 2}
          rtol: {type: number, exclusiveMinimum: 0}
          windows: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 2}
          repeats: {type: integer, minimum: 1}
          max_wall_time: {type: number, exclusiveMinimum: 0}
        required: [case, solvers, n_gel, rtol, windows, repeats, max_wall_time]
    required: [cases, target_error, reference, atol_ratio, solvers, n_gel, rtol, dense_max_n_gel, max_wall_time,
               skip_dominated, repeats, explicit, gci, scaling]
  stress:
    description: the stability stress map (docs/performance.md); read by workflow/rules/stress.smk
    type: object
    additionalProperties: false
    properties:
      max_wall_time: {type: number, exclusiveMinimum: 0}
      blocks:
        type: object
        propertyNames: {$ref: "#/definitions/safe_name"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            case: {$ref: "#/definitions/case_name"}
            set: {$ref: "#/definitions/option_values"}
            axes:
              type: object
              propertyNames: {$ref: "#/definitions/option_name"}
              additionalProperties:
                type: array
                items: {type: [string, number, boolean]}
                minItems: 1
          required: [case, axes]
    required: [max_wall_time, blocks]
# the sections whose values live only in config/config.yaml (the others have schema defaults)
required: [figures, consumers, analysis, headline, sensitivity, benchmark, stress]
