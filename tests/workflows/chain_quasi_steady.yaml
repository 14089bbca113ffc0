# Whole-chain verification (issue 5 b): the Sharpe rotor with the BEM plugin as a quasi-steady,
# frozen-uniform-inflow model, so that a direct linearisation is the reference
# (tests/chain/test_chain_verification.py::test_engine_chain_matches_direct_linearisation).
name: chain_quasi_steady
rotor: ../../workflows/rotors/sharpe.yaml
condition:
  rotor_speed: 1000          # rpm
  collective_pitch: 6        # degree (overridden by the sweep)
  air_density: 1.225         # kg/m^3
  speed_of_sound: 340.3      # m/s
sweep:
  parameter: collective_pitch
  values: [2, 10]            # degree
models:
  aerodynamics:
    plugin: bem
    stations: 12
    inflow: uniform
    dynamic_inflow: none
    section_model: quasi_steady
  structure:
    plugin: timoshenko
    elements: 10
  identifier:
    plugin: rma
    duration: 4.0            # s of chirp per multiblade coordinate
    estimator: transient
  stability:
    plugin: eigen
identification:
  azimuth_step: 5            # degree of rotor azimuth per time step
  modes: [flap1, lag1, torsion1, flap2]
output:
  directory: ../../results/chain_quasi_steady
  plots: false
