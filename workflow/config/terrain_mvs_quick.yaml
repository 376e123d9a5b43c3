# --quick: nadir only, 20 frames at 320x240. 004 Tables 1-2 analogue (scripts/reproduce.sh terrain_mvs; workflow/paper/terrain_mvs.yaml):
# mvs_depth on the generator's terrain surveys (nadir and oblique) at three flying heights and
# three relief levels, the dynamic search domain against the global depth range, 640x480.
bin: build/bin
out: out/reproduce/terrain_mvs_quick
paper: terrain_mvs
sequence_matrix:
  - name: "{trajectory}_h{altitude_m}_r{terrain_relief_m}"
    axes:
      trajectory: [survey_nadir]
      altitude_m: [40, 60, 80]
      terrain_relief_m: [18]
    generate: "--scene terrain --frames 20 --camera_rate_hz 2 --width 320 --height 240"
  - name: "{trajectory}_h{altitude_m}_r{terrain_relief_m}"
    axes:
      trajectory: [survey_nadir]
      altitude_m: [60]
      terrain_relief_m: [9, 36]
    generate: "--scene terrain --frames 20 --camera_rate_hz 2 --width 320 --height 240"
mvs:
  methods:
    dynamic: ""
    global: "--global_domain"
