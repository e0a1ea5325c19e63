# A workload the size of COSIVINA's scene-representation model (Zibner & Faubel style: visual, attention
# and working-memory fields over colour x space and shape x space, with their 1-D space and feature
# fields), used by benchmarks/run.py. It is a stand-in for cosivina_python's preset, which is not on this
# machine: six 100 x 100 fields with Mexican-hat lateral interaction and noise, six 1-D fields, 2-D <-> 1-D
# projections both ways and three Gauss stimuli per visual field. Counted the way COSIVINA counts
# elements (every field, kernel, projection, noise source and stimulus is one), it has ~170 elements.
name: scene_like
description: Benchmark workload the size of COSIVINA's scene representation (six 100x100 fields)
dt: 20 ms

parameters:
  tau: 40 ms
  noise: 0.2

kernels:
  mexican_2d: {kind: dog, excitatory: {amplitude: 8, sigma: 3}, inhibitory: {amplitude: -6, sigma: 6}}
  narrow_2d: {kind: gauss, amplitude: 4, sigma: 2, normalize: true}
  mexican_1d: {kind: dog, excitatory: {amplitude: 10, sigma: 3}, inhibitory: {amplitude: -7, sigma: 7}}
  smooth: {kind: gauss, amplitude: 1.5, sigma: 3}

elements:
  # colour x space and shape x space: visual, attention, working memory
  vis_colour_space: &vis2d {kind: field, shape: [100, 100], tau: "${tau}", resting_level: -5, sigmoid: {kind: exp, beta: 4},
                            lateral: [narrow_2d], global_inhibition: -0.0005, noise: "${noise}"}
  atn_colour_space: &atn2d {kind: field, shape: [100, 100], tau: "${tau}", resting_level: -7, sigmoid: {kind: exp, beta: 4},
                            lateral: [mexican_2d], global_inhibition: -0.002, noise: "${noise}"}
  wm_colour_space: &wm2d {kind: field, shape: [100, 100], tau: "${tau}", resting_level: -5, sigmoid: {kind: exp, beta: 4},
                          lateral: [mexican_2d], global_inhibition: -0.001, noise: "${noise}"}
  vis_shape_space: *vis2d
  atn_shape_space: *atn2d
  wm_shape_space: *wm2d
  # 1-D space and feature fields
  atn_space: &f1d {kind: field, shape: [100], tau: "${tau}", resting_level: -5, sigmoid: {kind: exp, beta: 4},
                   lateral: [mexican_1d], global_inhibition: -0.01, noise: "${noise}"}
  wm_space: *f1d
  atn_colour: *f1d
  atn_shape: *f1d
  cue_colour: *f1d
  cue_shape: *f1d
  # stimuli: three objects on each visual field
  object_1_colour: {kind: gauss_input, shape: [100, 100], center: [20, 30], sigma: [3, 3], amplitude: 6}
  object_2_colour: {kind: gauss_input, shape: [100, 100], center: [55, 70], sigma: [3, 3], amplitude: 6}
  object_3_colour: {kind: gauss_input, shape: [100, 100], center: [80, 15], sigma: [3, 3], amplitude: 6}
  object_1_shape: {kind: gauss_input, shape: [100, 100], center: [40, 30], sigma: [3, 3], amplitude: 6}
  object_2_shape: {kind: gauss_input, shape: [100, 100], center: [10, 70], sigma: [3, 3], amplitude: 6}
  object_3_shape: {kind: gauss_input, shape: [100, 100], center: [65, 15], sigma: [3, 3], amplitude: 6}
  colour_cue: {kind: gauss_input, shape: [100], center: [55], sigma: [3], amplitude: 5}

couplings:
  - {from: object_1_colour, to: vis_colour_space}
  - {from: object_2_colour, to: vis_colour_space}
  - {from: object_3_colour, to: vis_colour_space}
  - {from: object_1_shape, to: vis_shape_space}
  - {from: object_2_shape, to: vis_shape_space}
  - {from: object_3_shape, to: vis_shape_space}
  - {from: colour_cue, to: cue_colour}
  # visual -> attention and working memory (2-D -> 2-D)
  - {from: vis_colour_space, to: atn_colour_space, kernel: smooth}
  - {from: vis_shape_space, to: atn_shape_space, kernel: smooth}
  - {from: atn_colour_space, to: wm_colour_space, kernel: smooth}
  - {from: atn_shape_space, to: wm_shape_space, kernel: smooth}
  - {from: wm_colour_space, to: atn_colour_space, kernel: smooth, gain: -0.5}
  - {from: wm_shape_space, to: atn_shape_space, kernel: smooth, gain: -0.5}
  # 2-D -> 1-D: space (sum over the feature axis) and features (sum over space)
  - {from: atn_colour_space, to: atn_space, projection: {mapping: [drop, 0], compression: sum}, gain: 0.2}
  - {from: atn_shape_space, to: atn_space, projection: {mapping: [drop, 0], compression: sum}, gain: 0.2}
  - {from: wm_colour_space, to: wm_space, projection: {mapping: [drop, 0], compression: sum}, gain: 0.2}
  - {from: wm_shape_space, to: wm_space, projection: {mapping: [drop, 0], compression: sum}, gain: 0.2}
  - {from: atn_colour_space, to: atn_colour, projection: {mapping: [0, drop], compression: sum}, gain: 0.2}
  - {from: atn_shape_space, to: atn_shape, projection: {mapping: [0, drop], compression: sum}, gain: 0.2}
  # 1-D -> 2-D: the space fields and cues ridge back into the 2-D fields
  - {from: atn_space, to: atn_colour_space, projection: {mapping: [1]}, kernel: smooth, gain: 0.5}
  - {from: atn_space, to: atn_shape_space, projection: {mapping: [1]}, kernel: smooth, gain: 0.5}
  - {from: wm_space, to: wm_colour_space, projection: {mapping: [1]}, gain: 0.5}
  - {from: wm_space, to: wm_shape_space, projection: {mapping: [1]}, gain: 0.5}
  - {from: cue_colour, to: atn_colour_space, projection: {mapping: [0]}, gain: 1.5}
  - {from: cue_shape, to: atn_shape_space, projection: {mapping: [0]}, gain: 1.5}
  - {from: atn_colour, to: cue_colour, kernel: smooth, gain: 0.5}
  - {from: atn_shape, to: cue_shape, kernel: smooth, gain: 0.5}
