# 003 (../shared/papers/003_*.txt) Tables 1-3 as the paper prints them (SUN RGB-D, its monocular
# 3D detector + MOT): means over its categories, and the rows of the classes the generator has.
paper: "Research on Indoor 3D Semantic Mapping Based on ORB-SLAM2 and Multi-Object Tracking (003)"
table1_means: {mAP_0.25: 50.13, mAR_0.25: 59.32, mAP_0.50: 28.91, mAR_0.50: 34.44}
table2_means: {mAP_0.25: 57.2, mAR_0.25: 62.0, mAP_0.50: 43.2, mAR_0.50: 46.7}
table1_classes:
  chair: {AP_0.25: 40.56, AR_0.25: 52.69, AP_0.50: 19.84, AR_0.50: 29.62}
  sofa: {AP_0.25: 77.87, AR_0.25: 80.39, AP_0.50: 40.65, AR_0.50: 45.10}
  plant: {AP_0.25: 53.70, AR_0.25: 63.33, AP_0.50: 33.61, AR_0.50: 36.67}
  tv: {AP_0.25: 36.40, AR_0.25: 38.46, AP_0.50: 24.45, AR_0.50: 26.92}
  bookshelf: {AP_0.25: 50.85, AR_0.25: 61.76, AP_0.50: 29.69, AR_0.50: 35.29}
table3: {mATE_m: 0.17, mAOE_rad: 0.08, chair: {ATE_m: 0.24, AOE_rad: 0.28}, sofa: {ATE_m: 0.24, AOE_rad: 0.40},
         table: {ATE_m: 0.27, AOE_rad: -0.13}, bed: {ATE_m: 0.13, AOE_rad: 0.53}, cabinet: {ATE_m: 0.13, AOE_rad: -0.01}}
differences:
  - "data: the generator's indoor sequences (exact boxes from the scene) instead of SUN RGB-D's annotated frames; observations are the generator's instance masks (an oracle 2D segmenter) unless the study names a detector"
  - "003 detects boxes per frame from monocular images; semslam's map_objects fuses RGB-D observations over the sequence (the map's boxes are scored once per object, not per frame)"
  - "003's AOE has signs (a mean of signed errors); semslam's is the absolute yaw difference modulo a half turn"
