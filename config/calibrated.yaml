# The calibrated reading (docs/readings.md, docs/calibration.md): the constants of the best fit
# of `snakemake --cores 2 calibrate`, FITTED TO THE PAPER'S NUMBERS, not the physical reading.
# The Snakefile reads this file after config/config.yaml; its results are under
# results/readings/calibrated/. `label`, `base`, `overrides` and `analysis` are what the
# calibration writes (results/calibration/calibrated_reading.yaml, 6 digits, far inside their
# uncertainty: results/calibration/constants.csv); tests/test_readings.py checks them against
# it. `case_overrides` are the grids this reading needs to meet the accuracy target
# (max|h - h_ref| / max h <= 1e-3 against a 4x finer grid, `snakemake accuracy`).
reading_options:
  calibrated:
    label: "fitted to the paper's numbers"
    description: >-
      the joint calibration's best fit: Stokes-Einstein scaling of the gel's copper diffusivity
      (reading scale_copper_gel), mixing prefactor, k_f scale c, nu_DP and the release threshold
      fitted to the paper's published numbers
    # the best discrete reading: Stokes-Einstein scaling of the gel's copper diffusivity only (NOTES 5)
    base: scale_copper_gel
    overrides:
      mixing_prefactor: 3998.63           # fitted (box [0, 4000], at the bound; the Table's units give 4000)
      perm_b: 2.03594e+8                  # fitted: c = 0.814376 times the appendix estimate b = 2.5e8 (k_f -> c k_f)
      nu_dp: 3434.95                      # fitted (the Table prints 900)
      # the fit ran with the J cap raised: Scenario 2 at 3R reaches local J ~ 150 at these
      # constants; the engine's default cap of 10 would stop it
      max_volume_change: 1000.0
    analysis:
      release_threshold: 0.0614193        # fitted: tau_total = phi_b_total down to 6.1 % of its initial value
    # what was fitted: the claims registry's fit=True numbers (the headline marks them "fitted", not
    # reproduced) and these constants (P3 b is the fitted perm_b, not the appendix's estimate)
    fitted:
      numbers: true
      options: [mixing_prefactor, perm_b, nu_dp, release_threshold]
    # Scenario 2 from R_e = 2R swells to h ~ 3-9 H: the default grid (32/96) is up to 1.3e-2
    # off there; 128/384 meets 1e-3 (results/tables/accuracy.csv)
    case_overrides:
      s2_R2.00: {n_gel: 128, n_supernatant: 384, supernatant_first_cell: 0.03125}
      s2_R2.25: {n_gel: 128, n_supernatant: 384, supernatant_first_cell: 0.03125}
      s2_R2.50: {n_gel: 128, n_supernatant: 384, supernatant_first_cell: 0.03125}
      s2_R2.75: {n_gel: 128, n_supernatant: 384, supernatant_first_cell: 0.03125}
      s2_R3.00: {n_gel: 128, n_supernatant: 384, supernatant_first_cell: 0.03125}
