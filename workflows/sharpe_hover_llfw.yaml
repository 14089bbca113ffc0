# The Sharpe (1986) two-bladed hover rotor at lifting-line / free-wake fidelity: lead-lag stability against collective.
# Run with:  rotorstab run workflows/sharpe_hover_llfw.yaml
name: sharpe_hover_llfw
description: >
  Sharpe hingeless two-bladed rotor in hover, soft pitch link, zero precone and droop, 1000 rpm;
  collective 0-12 deg. Lifting line with free wake: vortex-lattice near wake merged into vortex particles (paper sec. 5).
rotor: rotors/sharpe.yaml
condition:
  rotor_speed: 1000          # rpm
  collective_pitch: 6        # degree (overridden by the sweep)
  air_density: 1.225         # kg/m^3
  speed_of_sound: 340.3      # m/s
sweep:
  parameter: collective_pitch
  start: 0                   # degree
  stop: 12
  step: 1
models:
  aerodynamics:
    plugin: llfw
    # The paper's wake (sec. 5) is a 4-revolution vortex lattice, 4 panels merged per particle and particles
    # dropped at 8 revolutions.  This study keeps the method and merging rule with a shorter wake and coarser
    # steps: about 40 s a case on 2 cores (12 panels and 10 deg steps about 450 s; docs/benchmarks.md).
    # With free perturbed wakes the paper's wake length identified worse here: the integral coherence of the
    # lag coordinates halved (docs/llfw.md).
    n_panels: 8                      # spanwise lifting-line panels
    azimuth_step: 15                 # degree, steady free-wake march
    near_wake_revolutions: 2         # vortex lattice kept for 2 revolutions (paper: 4)
    panels_per_particle: 4           # 4 lattice panels merged into one vortex particle (paper: 4)
    particle_max_age_revolutions: 4  # particles dropped after 4 revolutions (paper: 8)
    # identification runs: the perturbed wake moves with the unperturbed twin's free-wake geometry, so the
    # two wakes cannot part chaotically (the plugin's default; docs/llfw.md)
    perturbation_wake: reference
  structure:
    plugin: timoshenko
    elements: 20
  identifier:
    plugin: rma
    duration: 2.0            # s of chirp per multiblade coordinate
    frequency_min: 0.5       # Hz
    frequency_max: 60.0      # Hz
  stability:
    plugin: eigen
identification:
  azimuth_step: 15           # degree of rotor azimuth per time step (Nyquist 200 Hz at 1000 rpm)
  modes: [flap1, lag1, torsion1, flap2]
output:
  directory: ../results/sharpe_hover_llfw
  plots: true
