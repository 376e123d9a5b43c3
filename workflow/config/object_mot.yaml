# 003 Tables 1-3 analogue (scripts/reproduce.sh object_mot; workflow/paper/object_mot.yaml):
# map_objects on the generator's handheld sequences (10) with their own instance masks as
# observations, scored by eval_objects against the scene's exact boxes and per-frame tracks.
bin: build/bin
out: out/reproduce/object_mot
paper: object_mot
sequence_matrix:
  - name: "{trajectory}_s{seed}"
    axes:
      trajectory: [handheld]
      seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    generate: "--frames 300 --width 640 --height 480 --depth_noise --color_noise"
objects:
  methods:
    map_objects: ""
