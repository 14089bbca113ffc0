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
    # The paper's wake resolution (sec. 5): 12 panels, 10 deg steps, vortex lattice for 4 revolutions, then
    # particles; with the hover far-wake closure (prescribed far wake to 2 R below the disk, a semi-infinite
    # vortex cylinder beyond) instead of dropping particles at 8 revolutions; the root vortex drawn onto the
    # axis and the prescribed particles descending as the slipstream accelerates (the plugin's defaults
    # root_vortex: hub and far_wake_descent: accelerating), with which doubling the kept wake moves thrust,
    # power and inflow by under 1 % (docs/llfw.md, "Hover convergence and validation").  All but the last
    # are the plugin's defaults.
    n_panels: 12                     # spanwise lifting-line panels
    azimuth_step: 10                 # degree, steady free-wake march
    near_wake_revolutions: 4         # vortex lattice kept for 4 revolutions (paper: 4)
    free_wake_revolutions: 4         # particles convect freely from 4 revolutions, blended into the far wake by 5
    far_wake_depth: 2                # rotor radii below the disk: particles removed, vortex cylinder below
    panels_per_particle: 3           # 3 lattice panels merged into one vortex particle
    core_radius: 0.5                 # chords, initial vortex core: smooth blade-vortex passages at low thrust
    # lattice rows older than half a revolution convected with their velocity of the previous step every other
    # step: two thirds of the cost (docs/llfw.md and docs/sharpe.md give the effect on thrust and lag decay)
    wake_update_interval: 2
    # identification runs: the perturbed and twin runs move with the periodic wake of the steady state, turning
    # with the rotor (the frozen-wake linearisation; the plugin's default; docs/llfw.md)
    perturbation_wake: frozen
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
  azimuth_step: 10           # degree of rotor azimuth per time step (Nyquist 300 Hz at 1000 rpm)
  modes: [flap1, lag1, torsion1, flap2]
output:
  directory: ../results/sharpe_hover_llfw
  plots: true
