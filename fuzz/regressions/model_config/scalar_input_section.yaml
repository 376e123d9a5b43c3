name: m
task: segmentation
framework: onnx
model: model.onnx
input: 384
classes: [a, b]
