# The whole pipeline under the best fit of `snakemake --cores 2 calibrate` (docs/calibration.md):
# CALIBRATED, i.e. FITTED TO THE PAPER'S NUMBERS, not the physical reading. The default
# configuration (config/config.yaml alone) stays the physical reading.
# Use on top of config/config.yaml:
#   snakemake --cores 2 --configfile config/calibrated.yaml          # whole report, into results/
# It re-runs every simulation (their params change) and overwrites results/; run plain
# `snakemake` again to get the default back. The values are those of
# results/calibration/calibrated_overrides.yaml (best reading scale_copper_gel), rounded to
# 6 digits, far inside their uncertainty (results/calibration/constants.csv).
run_label: "calibrated: fitted to the paper's numbers"   # shown by the headline, the report, every figure
overrides:
  # the best discrete reading: Stokes-Einstein scaling of the gel's copper diffusivity only (NOTES 5)
  scale_copper_diffusivity: true
  scaled_copper_diffusivities: gel
  mixing_prefactor: 3999.99           # fitted (box [0, 4000], at the bound; the Table's units give 4000)
  perm_b: 2.03106e+8                  # fitted: c = 0.812425 times the appendix estimate b = 2.5e8 (k_f -> c k_f)
  nu_dp: 3427.87                      # fitted (the Table prints 900)
  # the fit ran with the J cap raised: Scenario 2 at 3R reaches local J ~ 150 at these constants
  # (grid-converged: results/calibration/); the engine's default cap of 10 would stop it
  max_volume_change: 1000.0
analysis:
  release_threshold: 0.0614225        # fitted: tau_total = phi_b_total down to 6.1 % of its initial value
