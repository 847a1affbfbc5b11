# Reproduction pipeline configuration (validated against workflow/schemas/config.schema.yaml).
# Physics lives in the engine: every simulation option is a `geldp options` key and is
# passed through unchanged. No constant here is fitted to the paper's numbers; the readings
# say which choices were made to match a published result (docs/readings.md).

# Re-run the simulations when an engine source file (src/geldp/engine/*.py) is
# newer than their results.
track_engine_sources: true

# A simulation that fails (ill-posed, step-size collapse, unphysical state, out of time):
#   marker: record it (results/readings/<reading>/sims/{case}.h5 is a failure marker), go on; the tables,
#           figures and report mark the case and the claims that need it "not computed"
#   fail:   the same, and its check_simulation job fails naming the case, time and cause,
#           so snakemake exits non-zero (use --keep-going to finish everything else)
failed_runs: marker

# Running on a cluster (profiles/slurm; docs/cluster.md). A local run reads only
# `resources` (and only where --resources limits them).
cluster:
  # simulations per job. case: one job per case (the finest targets; local runs, where
  # every job runs in the Snakemake process). family: one job per family of cases the
  # figures show together (Model I, Scenarios 1, 2, 3: 4 jobs for 21 cases), so that a
  # cluster job, a process of its own, imports the engine and loads its compiled kernels
  # once for all its cases; a figure target then runs its whole family.
  # profiles/slurm sets family.
  simulation_jobs: case
  # per job kind: runtime (minutes) and mem_mb, the SLURM request. Measured here: a
  # simulation < 1 s of solving and < 200 MB; a figure or table job 2-4 s and < 300 MB;
  # the limits leave wide headroom. A family job asks for `simulate` x its cases; a
  # group job for the sum of its members' runtimes (they run one after another).
  resources:
    simulate: {runtime: 15, mem_mb: 2000}   # the engine's own limit: max_wall_time (600 s)
    check: {runtime: 5, mem_mb: 1000}
    figure: {runtime: 10, mem_mb: 3000}
    table: {runtime: 15, mem_mb: 4000}

# The readings of the paper run side by side (docs/readings.md): each is a complete choice at
# the paper's open points, with its results under results/readings/<name>/. The first is the
# default reading: `fig_<label>` draws its figure. `figures_<name>` draws one reading's set.
readings: [physical, calibrated, as_printed]

# What each reading is (docs/readings.md): `base`, registry readings of the fidelity study
# (src/geldp/study/fidelity.py CHOICES, "+" composes) on top of the engine defaults; then its
# `overrides` and `case_overrides`; its `analysis` keys replace those below. `overrides` and
# `case_overrides` below apply to every reading, on top of its own. The calibrated reading is
# defined in config/calibrated.yaml (what `snakemake calibrate` writes, plus its grids).
reading_options:
  physical:
    label: "the engine's defaults"
    description: >-
      the engine's choices at the paper's open points (NOTES 1-10), no constant fitted; two
      choices were picked because a published result then holds (no mixing stress: s(1 M) =
      0.444 against 0.44; a fixed-fraction Scenario 3 inlet: the only one with a rapid
      transient swelling), and the report counts the rows they decide as such
    base: default
  as_printed:
    label: "the literal text"
    description: the literal text at every ambiguous point (NOTES 1-9)
    base: as_printed

# Options applied to every simulation of every reading (and to the parameter estimation), on
# top of the reading's own. Empty: each reading as defined above.
overrides: {}

# Per-case options on top of `overrides` (every reading). Changing one case's entry re-runs
# only that case (and the figures/tables that read it). Example:
#   case_overrides:
#     s1_1M: {n_gel: 64}
case_overrides: {}

# Which cases each figure shows; a figure target runs only these simulations.
# figures: which cases each figure shows, and its settings: by default its declaration's
# (src/geldp/report.py FIGURES; docs/config.md lists them); override any of them here, e.g.
#   figures:
#     ch2_figure1: {cases: [s1_1M, s1_5M]}

analysis:
  # tau_total: first time phi_b_total(t) <= release_threshold * phi_b_total(0)
  # (linear interpolation between stored times). The paper gives no definition.
  release_threshold: 0.01
  # tau_total at these thresholds too, in results/readings/<reading>/tables/metrics.csv
  release_thresholds_extra: [0.05, 0.1, 0.36787944117144233]
  # times (tau) of the F_DP and strain-rate profiles (Fig. app_figure2)
  profile_times: [0.1, 0.15, 0.25]
  # Model I heights rise monotonically, so t_max is ill-defined there; its strain rate
  # uses t_rise = first time h - h0 reaches this fraction of h_end - h0
  model1_rise_fraction: 0.9

headline:
  tolerance:
    parameter: 0.01      # relative, estimated parameters P1-P4
    relative: 0.10       # relative, numbers the paper prints with 2-4 digits
    approximate: 0.30    # relative, numbers the paper gives with "~" or "about"
    order_log10: 0.5     # |log10(ours/paper)|, order-of-magnitude claims (S3c)
  checks:
    steady_rate: 0.01         # a run ends steady: |dh/dt| over the last tenth of its window <= this x its peak
    m1_kept: 0.95             # M1 limit: the share of its largest strain a gel keeps at t_end ("permanent")
    m2_disturbed_min: 0.002   # M2: max |phi0 - line| / phi_in below this is no disturbance at all
    m2_slight_max: 0.1        # M2: "only slightly disturbed": at most a tenth of phi_in
    m2_linear_tol: 0.02       # M2: "recovers a linear profile": max |phi0 - line| / phi_in at t_end
    m3_convex_min: 0.005      # M3: Phi0 below its chord by at least this share of Phi0(0) ("pronounced")
    s1d_slightly: 0.5         # S1d: "slightly later": 0 < t_max - tau_total <= this x tau_total
    s1e_back: 0.1             # S1e: h(inf) ~ h(0): (h_end - h0) <= this x (h_max - h0)
    s2a_leading: 0.1          # S2a: "linear to leading order": higher-order terms <= a tenth of the linear one
    s2b_max_spread: 0.05      # S2b: max_t (max_R - min_R) phi_b_total / phi_b_total(0)
    s2c_force_floor: 0.01     # S2c, S2e: a force counts where it exceeds this x its largest magnitude
    s2e_share: 0.9            # S2e: "predominantly": |f_el| > |f_DP| (and f_el < 0) over this share of the relaxation
    s3b_equal_tol: 0.005      # S3b: spread of the four end heights, 0-5 M (units of H)
    s3b_bound_tol: 1.0e-6     # S3b: 0 M bound copper constant: max |phi_b_total - phi_b_total(0)| / phi_b_total(0)
  # the counterfactual runs the headline tries for each row a reading misses, or whose runs cannot
  # tell (one open choice changed, src/geldp/study/claims.py COUNTERFACTUALS; a reading that made
  # the choice runs none)
  counterfactuals: [mixing_stress, no_mixing_stress, interface_physical, inlet_fixed, inlet_flux, no_copper_scaling,
                    long_window, kf0_appendix, kf0_table]
  # the stated ranges of the analysis choices: a verdict that flips inside them is marked marginal
  # (with what flips it), and so is a number inside the last tenth of its band
  marginal:
    release_threshold_factors: [0.5, 2.0]   # tau_total's threshold halved and doubled (the paper defines none)
    check_factors: [0.5, 2.0]               # every check threshold above halved and doubled
    band_edge: 0.1

plot:
  dpi: 150               # PNG resolution of the default reading's figures (written as PNG and PDF)
  dpi_other_readings: 100  # PNG resolution of every other reading's figures (PNG only: the reproduction document's)

# Fidelity study (`snakemake --cores 2 sensitivity`, docs/fidelity.md): every headline case
# under each reading of the paper (registry: src/geldp/study/fidelity.py CHOICES, overrides
# on top of the engine defaults, independent of `overrides` above), and one-parameter scans
# that say what it would take to reach the numbers no reading reproduces.
sensitivity:
  readings: [default, kf0_table, kf0_4e-19_everywhere, mixing_1000, mixing_table_units,
             interface_literal, inlet_flux, outlet_outflow, scale_copper, scale_copper_gel, nu_dp_constant, acid_3083,
             supernatant_fixed, as_printed]
  # the cases each reading runs: the headline cases with 5 of the 9 Scenario 2 radii and 3
  # of the 5 Model I alphas (keeps `snakemake --cores 2 sensitivity` well under 3 minutes)
  cases: [model1_alpha10, model1_alpha20, model1_alpha770, s1_1M, s1_2M, s1_5M, s2_R1.00, s2_R1.50,
          s2_R2.00, s2_R2.50, s2_R3.00, s3_0M, s3_1M, s3_2M, s3_5M]
  conservation_tol: 1.0e-6     # max relative drift of copper / acid (net of inflow)
  limits:                      # engine options that bound each run of the study
    max_steps: 20000           # a healthy run takes < 1000 steps; a run that crawls without a detector
                               # firing is a "step-size collapse" here, whatever the machine's speed
    max_wall_time: 60.0        # s, only a guard against a hang (machine-dependent; a healthy run takes < 1 s)
  scans:
    mixing:                    # NOTES 2 (engine default 0; the Table's units give 4000)
      option: mixing_prefactor
      values: [0, 10, 100, 250, 1000, 2000, 4000]
      targets: [S1c 1M, S1c 5M, S1c ratio, S1b 1M, S2a 3R, S2a ratio, S3a 5M]
      base: default
    nu_dp:                     # the mobility
      option: nu_dp
      values: [900, 1800, 2700, 3600, 5400, 7200, 14400]
      targets: [S1c 1M, S1c 5M, S1c ratio, S2a 3R, S2a ratio, S3a 5M, S3a ratio]
      base: default
    reaction_rate:             # release time S1a
      option: reaction_rate
      values: [12500, 25000, 50000, 100000, 200000, 400000]
      targets: [S1a 1M, S1a 2M, S1a 5M]
      base: default
    release_threshold:         # release time S1a: the definition of tau_total (analysis only)
      option: analysis.release_threshold
      values: [0.002, 0.005, 0.01, 0.02, 0.05, 0.1]
      targets: [S1a 1M, S1a 2M, S1a 5M]
      base: default
    pressure_drop:             # Scenario 3 rate S3a
      option: pressure_drop
      values: [0.05, 0.1, 0.2, 0.5, 1.0]
      targets: [S3a 5M]
      base: default

# Joint calibration (`snakemake --cores 2 calibrate`, docs/calibration.md): least-squares fit of
# the constants the paper does not pin down (mixing prefactor, a factor c on k_f, nu_DP, the
# release threshold of tau_total) to its published numbers (claims registry, fit=True), under
# each discrete reading below (fidelity registry names, "+" composes); errors, profiles,
# held-out predictions, leave one out, the verdict. It does not change this configuration:
# config/calibrated.yaml runs the pipeline under the best fit.
calibration:
  readings: [default, scale_copper, inlet_flux, inlet_flux+scale_copper, scale_copper_gel]
  grid: coarse           # 16/48 cells (Scenario 2: 32/96), short windows (docs/calibration.md)
  starts: 4              # the multi-start: every fixed-fraction reading from each of 4 starts
  n_profile: 3           # profile points spread over each constant's box (+2 near the optimum)
  m_max_relaxed: 64000   # the mixing prefactor's bound in the relaxed-bound fit

# Performance study (`snakemake --cores 2 benchmark`, docs/performance.md): work-precision of
# the headline cases against a converged reference, and the grid convergence index (GCI).
# Grids: N gel cells, 3N supernatant cells, the first 4/N wide (N = 32 is the engine's default grid).
benchmark:
  cases: [model1_alpha20, s1_1M, s1_5M, s2_R3.00, s3_5M]
  target_error: 1.0e-3          # max_t |h - h_ref| at which solvers are compared
  reference: {n_gel: 256, rtol: 1.0e-9}
  atol_ratio: 1.0e-4            # atol = atol_ratio * rtol (defaults: 1e-5, 1e-9)
  solvers: [cvode, scipy_bdf, scipy_bdf_dense]   # first = the baseline of the ratios
  n_gel: [16, 32, 64]
  rtol: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]   # 1e-7 added nothing at the target error 1e-3 and cost 40 % of the study
  dense_max_n_gel: 32           # plain scipy BDF (dense FD Jacobian) only up to this grid
  max_wall_time: 3              # seconds per sweep run (the run fails cleanly beyond: "out of time"); 100x
                                # the slowest CVODE run, and above every solver's fastest run at the target
                                # error; the reference and GCI runs get 10x. At 30 s, scipy BDF's runs of
                                # s3_5M took 197 s of the study's 261 s
  skip_dominated: true          # a setting is not run (row "not run") when one of the same solver with a grid
                                # no finer and a tolerance no tighter ran out of max_wall_time: it could only
                                # be slower. It changes no ratio at equal error (a run out of time is never the
                                # fastest one meeting it); it took 18 of the 39 s of scipy BDF's s3_5M sweep
  repeats: 2                    # best of, for runs under 2 s
  explicit: {window: 1.0e-3, dt_start: 1.0e-4, dt_min: 1.0e-9, accept: 1.0e-4}
  gci: {n_gel: [64, 128, 256], rtol: 1.0e-9}
  # the accuracy of every reading's grid (`snakemake --cores 2 accuracy`): each case against a
  # grid `factor` times finer at the same tolerances; a reading's grid must give
  # max_t |h - h_ref| / max_t h_ref <= max_relative_error (config/calibrated.yaml's grids)
  accuracy: {factor: 4, max_relative_error: 1.0e-3}
  # how the cost grows (`snakemake --cores 2 scaling`, not part of `benchmark`): integrator
  # and total wall time of one case against the grid N (at rtol, tight enough that the finest
  # grids pass the grid-scale monitor: at the default 1e-5 it flags N = 1024) and against the
  # time window (fractions of the case's t_end, default grid and tolerances); best of repeats
  # what a study costs (`snakemake study_cost`, docs/performance.md): the target from empty at
  # each size (config overrides, smallest first) and number of local cores
  studies:
    target: calibrate
    cores: [1, 2]
    sizes:
      small: {calibration: {readings: [default], starts: 1, n_profile: 2}}
      full: {}
  scaling:
    case: s1_1M
    solvers: [cvode, scipy_bdf]
    n_gel: [16, 32, 64, 128, 256, 512, 1024]
    rtol: 1.0e-7
    windows: [0.0625, 0.125, 0.25, 0.5, 1.0]
    repeats: 2
    max_wall_time: 60

# Stability stress map (`snakemake --cores 2 stress`): blocks of option sweeps (cartesian
# product of `axes` on top of `set`, from a base case), one job per run, each with a
# wall-clock budget. 1 M acid = acid_fraction 0.006.
stress:
  max_wall_time: 5.0            # seconds per run (engine option max_wall_time)
  blocks:
    s1:                         # acid level x grid x tolerance
      case: s1_1M
      axes: {acid_fraction: [0.006, 0.012, 0.03, 0.06], n_gel: [20, 32, 64], rtol: [1.0e-3, 1.0e-5, 1.0e-7]}
    s2:                         # exclusion radius to 5 R
      case: s2_R1.00
      axes: {exclusion_radius_ratio: [1.0, 2.0, 3.0, 4.0, 5.0], acid_fraction: [0.006, 0.03, 0.06], n_gel: [20, 32], rtol: [1.0e-3, 1.0e-5]}
    s3:                         # pressure drop to 1
      case: s3_1M
      axes: {pressure_drop: [0.1, 0.3, 1.0], acid_fraction: [0.006, 0.03, 0.06], n_gel: [20, 32, 64], rtol: [1.0e-3, 1.0e-5]}
    s2_nu_dp_constant:          # the constant-nu_DP reading (NOTES 6), ill-posed at large R_e
      case: s2_R1.00
      set: {nu_dp_mode: constant}
      axes: {exclusion_radius_ratio: [1.0, 2.0, 3.0, 4.0, 5.0], acid_fraction: [0.006, 0.06], n_gel: [20, 32]}
    model1_alpha:               # small supernatants: Phi_f -> 0 (README: collapse below alpha = 9)
      case: model1_alpha20
      axes: {alpha: [1.0, 2.0, 5.0, 9.0, 20.0], n_gel: [20, 32], rtol: [1.0e-3, 1.0e-5]}
    model1_unchecked:           # constant nu_DP without the parabolicity check: must not hang
      case: model1_alpha20
      set: {nu_dp_mode: constant, check_parabolicity: false}
      axes: {n_gel: [20, 32]}
    s1_step_budget:             # a step budget (max_steps) far below what the run needs
      case: s1_1M
      set: {max_steps: 50}
      axes: {acid_fraction: [0.006, 0.06], n_gel: [20, 32]}
    s3_scipy_bdf:               # a slow integrator against the budget
      case: s3_5M
      set: {solver: scipy_bdf}
      axes: {n_gel: [20, 32], rtol: [1.0e-3, 1.0e-5, 1.0e-7]}
    s3_inlet_flux:              # the flux inlet reading (NOTES 4)
      case: s3_5M
      set: {inlet_condition: flux}
      axes: {pressure_drop: [0.1, 0.3, 1.0], n_gel: [20, 32]}
