$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the geldp reproduction pipeline (config/config.yaml)
type: object
additionalProperties: false
definitions:
  option_values:
    # Placeholder: geldp.pipeline.validation (workflow/rules/validate.smk) replaces it, before any job,
    # with one property per engine option generated from geldp.engine.parameters.OPTIONS (type,
    # range, allowed values; no other keys), so the ranges live only in the engine.
    # `python -m geldp.pipeline.validation --schema` prints the generated schema.
    description: geldp option overrides (keys from `geldp options`; ranges from the engine)
    type: object
    additionalProperties:
      type: [string, number, boolean]
  case_name:
    # Placeholder: replaced by an enum of geldp.engine.cases.CASES (`geldp cases --all`).
    type: string
  option_name:
    # Placeholder: replaced by an enum of the engine options (geldp.engine.parameters.OPTIONS).
    type: string
  profile_name:
    # Placeholder: replaced by an enum of geldp.engine.parameters.PROFILE_NAMES.
    type: string
  reading_name:
    # Placeholder: replaced by an enum of the fidelity study's readings (geldp.study.fidelity.CHOICES).
    type: string
  reading_combination:
    # Placeholder: replaced by a pattern of fidelity reading names joined by "+" (geldp.study.fidelity.CHOICES).
    type: string
  scan_target:
    # Placeholder: replaced by an enum of the scan targets (geldp.study.claims.scan_targets()).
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
    pattern: "^(?![\\s\\S]*[\\x00-\\x1f])[^\\x00-\\x1f\\x7f<>`*\\\\${}%\\u200b-\\u200f\\u2028-\\u202e\\u2066-\\u2069]*$"
    x-allowed: >-
      one line of at most 120 characters, without control or invisible formatting characters
      and without < > ` * \ $ { } %
  pipeline_reading_name:
    # a name that becomes a folder (results/readings/<name>/), a wildcard value and a rule name
    type: string
    maxLength: 32
    pattern: "^[a-z][a-z0-9_]*$"
    x-allowed: 1-32 characters, lower-case letters, digits and _, starting with a letter
  pipeline_reading:
    type: object
    additionalProperties: false
    properties:
      label:
        description: the reading's name as the headline, the report and its figures show it
        $ref: "#/definitions/label"
      description:
        description: one sentence on what the reading is (the readings table)
        $ref: "#/definitions/text"
      base:
        description: fidelity registry readings (src/geldp/study/fidelity.py CHOICES) joined by "+"
        $ref: "#/definitions/reading_combination"
        default: default
      overrides:
        description: engine options of this reading, on top of base
        $ref: "#/definitions/option_values"
        default: {}
      case_overrides:
        description: per-case engine options of this reading (e.g. a finer grid where it needs one)
        type: object
        propertyNames: {$ref: "#/definitions/case_name"}
        additionalProperties: {$ref: "#/definitions/option_values"}
        default: {}
      analysis:
        description: analysis keys of this reading, replacing config analysis
        type: object
        additionalProperties: false
        properties:
          release_threshold: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        default: {}
      fitted:
        description: what of this reading was fitted to the paper's numbers (its headline marks those rows fitted)
        type: object
        additionalProperties: false
        properties:
          numbers: {description: "fitted to the claims registry's fit=True numbers", type: boolean, default: false}
          options: {description: "the engine options and analysis keys whose values were fitted", type: array, uniqueItems: true, items: {type: string, pattern: "^[a-z_]+$"}, default: []}
        default: {}
    required: [label]
  text:
    # a sentence that lands in HTML and reStructuredText: the label's characters, longer
    type: string
    maxLength: 400
    pattern: "^(?![\\s\\S]*[\\x00-\\x1f])[^\\x00-\\x1f\\x7f<>`*\\\\${}%\\u200b-\\u200f\\u2028-\\u202e\\u2066-\\u2069]*$"
    x-allowed: >-
      one line of at most 400 characters, without control or invisible formatting characters
      and without < > ` * \ $ { } %
  safe_name:
    # a name that becomes part of a file name (results/<study>/<name>...)
    type: string
    maxLength: 64
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"
    x-allowed: >-
      1-64 characters: letters, digits and _ . + - (not starting with a dot or a sign; no / or spaces)
  case_list:
    type: array
    uniqueItems: true
    items: {$ref: "#/definitions/case_name"}
    minItems: 1
  job_resources:
    type: object
    additionalProperties: false
    properties:
      runtime: {type: integer, minimum: 1, maximum: 100000}
      mem_mb: {type: integer, minimum: 1, maximum: 10000000}
    required: [runtime, mem_mb]
  times:
    type: array
    uniqueItems: true
    items: {type: number, minimum: 0, maximum: 1.0e+6}
    minItems: 1
properties:
  track_engine_sources:
    description: re-run simulations when an engine source file (src/geldp/engine/*.py) is newer than their results
    type: boolean
    default: true
  readings:
    description: >-
      the readings of the paper run side by side, each with its results under
      results/readings/<name>/ (docs/readings.md); names of reading_options. The first is the
      default reading: fig_<label> draws its figure
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/definitions/pipeline_reading_name"}
    default: [physical, calibrated, as_printed]
  reading_options:
    description: >-
      what each reading is: base (fidelity registry readings joined by "+", on top of the engine
      defaults), then its overrides and case_overrides; its analysis keys replace config
      analysis. config/calibrated.yaml defines calibrated
    type: object
    propertyNames: {$ref: "#/definitions/pipeline_reading_name"}
    additionalProperties: {$ref: "#/definitions/pipeline_reading"}
    default: {}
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
          simulate: {description: "one simulation (a family job asks for this times its cases)", $ref: "#/definitions/job_resources", default: {runtime: 15, mem_mb: 2000}}
          check: {description: "one check of a simulation result", $ref: "#/definitions/job_resources", default: {runtime: 5, mem_mb: 1000}}
          figure: {description: "one figure", $ref: "#/definitions/job_resources", default: {runtime: 10, mem_mb: 3000}}
          table: {description: "one table or report job (a study job asks for the profile's default-resources)", $ref: "#/definitions/job_resources", default: {runtime: 15, mem_mb: 4000}}
  overrides:
    description: "engine options applied to every simulation and to the parameter estimation (empty: the engine defaults, its choices for the paper's ambiguous points)"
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
    # Placeholder: replaced by one entry per figure of geldp.report.FIGURES, each with that
    # figure's keys and their defaults (geldp.pipeline.config_schema.figures_schema).
    description: "which cases each figure shows; a figure target runs only these simulations"
  analysis:
    description: "post-processing definitions the paper leaves open"
    type: object
    additionalProperties: false
    properties:
      release_threshold: {description: "tau_total is the first time the bound copper falls to this fraction of its initial value (linear interpolation; the paper gives no definition)", type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01}
      release_thresholds_extra:
        description: "tau_total at these thresholds too, in results/readings/<reading>/tables/metrics.csv"
        type: array
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        default: []
      profile_times: {description: "times (tau) of the F_DP and strain-rate profiles (Fig. app_figure2)", $ref: "#/definitions/times"}
      model1_rise_fraction: {description: "Model I strain rate uses the first time h - h0 reaches this fraction of h_end - h0", type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9}
    required: [release_threshold, profile_times]
  headline:
    description: "how each claim of the headline table is judged"
    type: object
    additionalProperties: false
    properties:
      tolerance:
        description: "relative tolerances of the verdicts, by kind of claim"
        type: object
        additionalProperties: false
        properties:
          parameter: {description: "estimated parameters P1-P4", type: number, minimum: 0}
          relative: {description: "numbers the paper prints with 2-4 digits", type: number, minimum: 0}
          approximate: {description: "numbers the paper gives with ~ or about", type: number, minimum: 0}
          order_log10: {description: "order-of-magnitude claims: |log10(ours/paper)|", type: number, minimum: 0}
        required: [parameter, relative, approximate, order_log10]
      checks:
        description: "thresholds of the qualitative claims"
        type: object
        additionalProperties: false
        properties:
          steady_rate: {description: "a run ends steady when |dh/dt| over the last tenth of its window is at most this times its peak |dh/dt| (M1 limit, S1e, S3b)", type: number, minimum: 0}
          m1_kept: {description: "M1 limit: the share of its largest strain a gel keeps at t_end (permanent)", type: number, minimum: 0, maximum: 1}
          m2_disturbed_min: {description: "M2: the least max |phi0 - line| / phi_in that counts as a disturbance", type: number, minimum: 0}
          m2_slight_max: {description: "M2: the largest disturbance that is still slight", type: number, minimum: 0}
          m2_linear_tol: {description: "M2: max |phi0 - line| / phi_in at t_end (recovered)", type: number, minimum: 0}
          m3_convex_min: {description: "M3: how far below its chord Phi0 must lie, relative to Phi0(0)", type: number, minimum: 0}
          s1d_slightly: {description: "S1d: t_max - tau_total at most this times tau_total (slightly later)", type: number, minimum: 0}
          s1e_back: {description: "S1e: (h_end - h0) / (h_max - h0) at most this (back at h0)", type: number, minimum: 0}
          s2a_leading: {description: "S2a: the higher-order terms of a cubic fit of s(R_e/R) at most this times the linear one", type: number, minimum: 0}
          s2b_max_spread: {description: "S2b: max over t of the spread of phi_b_total / phi_b_total(0) across radii", type: number, minimum: 0}
          s2c_force_floor: {description: "S2c, S2e: a force counts where it exceeds this times its largest magnitude", type: number, minimum: 0}
          s2e_share: {description: "S2e: the share of the relaxation where |f_el| > |f_DP| and f_el < 0", type: number, minimum: 0, maximum: 1}
          s3b_equal_tol: {description: "S3b: spread of the four end heights (0-5 M, units of H)", type: number, minimum: 0}
          s3b_bound_tol: {description: "S3b: the 0 M bound copper is constant when max |phi_b_total - phi_b_total(0)| / phi_b_total(0) is at most this", type: number, minimum: 0}
        required: [steady_rate, m1_kept, m2_disturbed_min, m2_slight_max, m2_linear_tol, m3_convex_min, s1d_slightly, s1e_back,
                   s2a_leading, s2b_max_spread, s2c_force_floor, s2e_share, s3b_equal_tol, s3b_bound_tol]
      counterfactuals:
        description: "the counterfactual runs (one open choice changed) the headline tries for the rows a reading misses or whose runs cannot tell (a window too short); [] tries none (the causes then name the analysis choices and the other readings only)"
        type: array
        uniqueItems: true
        items: {$ref: "#/definitions/counterfactual_name"}
      marginal:
        description: "the stated ranges of the analysis choices a verdict is tried under (a verdict that flips inside them is marked marginal) and the band's edge"
        type: object
        additionalProperties: false
        properties:
          release_threshold_factors: {description: "tau_total's release threshold times each of these", type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
          check_factors: {description: "every check threshold times each of these", type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
          band_edge: {description: "a number inside its band by less than this share of the band's half-width is marginal", type: number, minimum: 0, maximum: 1}
        required: [release_threshold_factors, check_factors, band_edge]
    required: [tolerance, checks, counterfactuals, marginal]
  plot:
    description: "figure output"
    type: object
    additionalProperties: false
    default: {}
    properties:
      dpi: {description: "PNG resolution of the default reading's figures (written as PNG and PDF)", type: integer, minimum: 30, maximum: 1200, default: 150}
      dpi_other_readings: {description: "PNG resolution of every other reading's figures (PNG only, shown side by side in results/reproduction.html)", type: integer, minimum: 30, maximum: 1200, default: 100}
  sensitivity:
    description: the fidelity study (docs/fidelity.md); readings are names from geldp.study.fidelity.CHOICES
    type: object
    additionalProperties: false
    properties:
      readings:
        description: "the readings each case runs under"
        type: array
        uniqueItems: true
        items: {$ref: "#/definitions/reading_name"}
        minItems: 1
      cases: {description: "the cases each reading runs", $ref: "#/definitions/case_list"}
      conservation_tol: {description: "max relative drift of copper and acid (net of inflow)", type: number, exclusiveMinimum: 0, default: 1.0e-6}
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
              uniqueItems: true
              items: {type: number}
              minItems: 2
            targets:
              type: array
              uniqueItems: true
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
          the discrete readings fitted: names of geldp.study.fidelity.CHOICES, composed with "+"
          (overrides merged left to right)
        type: array
        uniqueItems: true
        items: {$ref: "#/definitions/reading_combination"}
        minItems: 1
        default: [default, scale_copper, inlet_flux, inlet_flux+scale_copper, scale_copper_gel]
      grid:
        description: per-scenario grids of the fit (geldp.study.calibration.forward.GRIDS; coarse = 16/48 cells, 32/96 for Scenario 2)
        enum: [coarse, all16, default, fine]
        default: coarse
      starts:
        description: >-
          the multi-start's starts: the first n of geldp.study.calibration.fit.STARTS (the engine
          default, the Table's units, two points spread over the box); the Scenario 1 fits start
          from the first three of them
        type: integer
        minimum: 1
        maximum: 4
        default: 4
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
      cases: {description: "the cases of the work-precision study", $ref: "#/definitions/case_list"}
      target_error: {description: "max_t |h - h_ref| at which solvers are compared", type: number, exclusiveMinimum: 0}
      solvers:
        description: "the integrators compared; the first, cvode, is the baseline of the ratios"
        type: array
        uniqueItems: true
        items: {enum: [cvode, scipy_bdf, scipy_bdf_dense]}
        minItems: 1
      n_gel: {description: "gel cells of the sweep (3N supernatant cells, the first 4/N wide)", type: array, uniqueItems: true, items: {type: integer, minimum: 4}, minItems: 1}
      rtol: {description: "relative tolerances of the sweep", type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      max_wall_time: {description: "seconds per sweep run (out of time beyond); the reference and GCI runs get 10x", type: number, exclusiveMinimum: 0}
      skip_dominated: {description: "skip a setting when one of the same solver with a grid no finer and a tolerance no tighter ran out of time", type: boolean}
      reference:
        description: "the converged reference"
        type: object
        additionalProperties: false
        properties:
          n_gel: {description: "its gel cells", type: integer, minimum: 4}
          rtol: {description: "its relative tolerance", type: number, exclusiveMinimum: 0}
        required: [n_gel, rtol]
      atol_ratio: {description: "atol = atol_ratio * rtol", type: number, exclusiveMinimum: 0}
      dense_max_n_gel: {description: "plain scipy BDF (dense finite-difference Jacobian) only up to this grid", type: integer, minimum: 4}
      repeats: {description: "best of this many, for runs under 2 s", type: integer, minimum: 1}
      explicit:
        description: "the explicit-stepping comparison over a short window"
        type: object
        additionalProperties: false
        properties:
          window: {description: "the window (tau)", type: number, exclusiveMinimum: 0}
          dt_start: {description: "first step", type: number, exclusiveMinimum: 0}
          dt_min: {description: "smallest step before the run counts as collapsed", type: number, exclusiveMinimum: 0}
          accept: {description: "error accepted against the reference", type: number, exclusiveMinimum: 0}
        required: [window, dt_start, dt_min, accept]
      accuracy:
        description: the accuracy of every reading's grid (`snakemake accuracy`)
        type: object
        additionalProperties: false
        default: {}
        properties:
          factor: {description: "how many times finer the reference grid is", type: integer, minimum: 2, maximum: 8, default: 4}
          max_relative_error: {description: "the target: max_t |h - h_ref| / max_t h_ref", type: number, exclusiveMinimum: 0, default: 1.0e-3}
      gci:
        description: "the grid convergence index"
        type: object
        additionalProperties: false
        properties:
          n_gel: {description: "its three grids, refined by one ratio", type: array, uniqueItems: true, items: {type: integer, minimum: 4},
                  minItems: 3, maxItems: 3}
          rtol: {description: "its relative tolerance", type: number, exclusiveMinimum: 0}
        required: [n_gel, rtol]
      studies:
        description: "what a study costs against its size and the local cores (`snakemake study_cost`)"
        type: object
        additionalProperties: false
        properties:
          target: {description: "the study target (its forward runs are counted)", enum: [calibrate]}
          cores:
            description: "the numbers of local cores (`--cores`)"
            type: array
            uniqueItems: true
            items: {type: integer, minimum: 1}
            minItems: 1
          sizes:
            description: "each size of the study: config overrides (validated by the copy's own run), smallest first"
            type: object
            minProperties: 1
            additionalProperties: {type: object}
        required: [target, cores, sizes]
      scaling:
        description: "how the cost grows with the grid and the time window (`snakemake scaling`)"
        type: object
        additionalProperties: false
        properties:
          case: {description: "the case", $ref: "#/definitions/case_name"}
          solvers:
            description: "the integrators"
            type: array
            uniqueItems: true
            items: {enum: [cvode, scipy_bdf, scipy_bdf_dense]}
            minItems: 1
          n_gel: {description: "gel cells", type: array, uniqueItems: true, items: {type: integer, minimum: 4}, minItems: 2}
          rtol: {description: "relative tolerance (tight enough that the finest grids pass the grid-scale monitor)", type: number, exclusiveMinimum: 0}
          windows: {description: "time windows, fractions of the case's t_end", type: array, uniqueItems: true, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 2}
          repeats: {description: "best of this many", type: integer, minimum: 1}
          max_wall_time: {description: "seconds per run", type: number, exclusiveMinimum: 0}
        required: [case, solvers, n_gel, rtol, windows, repeats, max_wall_time]
    required: [cases, target_error, reference, atol_ratio, solvers, n_gel, rtol, dense_max_n_gel, max_wall_time,
               skip_dominated, repeats, explicit, gci, scaling]
  stress:
    description: the stability stress map (docs/performance.md); read by workflow/rules/stress.smk
    type: object
    additionalProperties: false
    properties:
      max_wall_time: {description: "seconds per run (engine option max_wall_time)", type: number, exclusiveMinimum: 0}
      blocks:
        description: "block name -> option sweep: the cartesian product of `axes` on top of `set`, from the base `case` (at least one block)"
        type: object
        minProperties: 1
        propertyNames: {$ref: "#/definitions/safe_name"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            case: {$ref: "#/definitions/case_name"}
            set: {$ref: "#/definitions/option_values"}
            axes:
              description: "option -> the values it sweeps (at least one option: a map needs an axis)"
              type: object
              minProperties: 1
              propertyNames: {$ref: "#/definitions/option_name"}
              additionalProperties:
                type: array
                uniqueItems: true
                items: {type: [string, number, boolean]}
                minItems: 1
          required: [case, axes]
    required: [max_wall_time, blocks]
# the sections whose values live only in config/config.yaml (the others have schema defaults)
required: [analysis, headline, sensitivity, benchmark, stress]
