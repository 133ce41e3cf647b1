input_width: 512
input_height: 512
channel_order: rgb
mean: [123.675, 116.28, 103.53]
std: [58.395, 57.12, 57.375]
output: logits
num_classes: 150
confidence: softmax
classes: ade20k
