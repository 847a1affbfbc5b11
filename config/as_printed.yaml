# The paper "as printed": the literal text at every ambiguous point (NOTES.md 1-9).
# Use on top of config/config.yaml:
#   snakemake --cores 2 --configfile config/as_printed.yaml            # whole report, into results/
#   snakemake --cores 2 --configfile config/as_printed.yaml sensitivity  # + the study, same table
# It re-runs every simulation (their params change) and overwrites results/; run plain
# `snakemake` again to get the default back. For a separate directory see docs/fidelity.md.
# Must equal geldp.study.fidelity.AS_PRINTED (tests/test_fidelity.py checks it).
overrides:
  bare_permeability_m2: 1.0e-19        # NOTES 1: the Table's k_f0 (a, b from it)
  mixing_prefactor: 4000.0             # NOTES 2: kB T/(v_c pbar) from the Table's units
  interface_flux_scaling: literal      # NOTES 3: Eq. ch2_dless_bc without the factor alpha
  inlet_condition: flux                # NOTES 4: Q+ = phi_f U at Z = 0 (the text)
  outlet_condition: no_flux            # NOTES 4: zero solute flux at the top (the text)
  scale_copper_diffusivity: true       # NOTES 5: the text argues Stokes-Einstein for Scenario 2
  nu_dp_mode: local_permeability       # NOTES 6: eta_DP = R_e^2/(2 k_f(phi_s)), the text after Eq. ch_2_eta_DP
  supernatant_acid_diffusivity: 3083.0  # NOTES 8: the Table's xi^(a)_+ = 5.2e-3
  supernatant_domain: fixed            # NOTES 9: the paper's approximation [1, 2]
