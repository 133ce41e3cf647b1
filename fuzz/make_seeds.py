#!/usr/bin/env python3
"""Writes the committed seed corpora of the fuzz targets into fuzz/corpus/<target>/.

The seeds are made here rather than copied: the shared real samples may not be redistributed
in this repository (../shared/data/README.md), so scripts/fuzz.sh adds them to the working
corpus at run time when they are present. PNGs are written with zlib (no image library), small
(<= 64x48) so that the fuzzers mutate headers and chunks rather than pixels.
"""
import os
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def chunk(kind, data):
    c = struct.pack(">I", len(data)) + kind + data
    return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(width, height, bit_depth, color_type, rows, interlace=0, extra=b""):
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[color_type]
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, interlace)
    raw = b""
    bpp = max(1, channels * bit_depth // 8)
    for r in rows:
        raw += b"\x00" + r[: (width * channels * bit_depth + 7) // 8]
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def gray16(width, height, value):
    return [b"".join(struct.pack(">H", value + (u + v) % 64) for u in range(width))
            for v in range(height)]


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def images():
    depth = png(64, 48, 16, 0, gray16(64, 48, 1500))
    write("fuzz_depth_png", "depth_64x48.png", depth)
    write("fuzz_depth_png", "depth_interlaced.png", png(17, 13, 16, 0, gray16(17, 13, 7000), 1))
    write("fuzz_depth_png", "depth_8bit.png", png(8, 6, 8, 0, [bytes(range(8))] * 6))
    lying = bytearray(png(4, 4, 16, 0, gray16(4, 4, 1000)))
    lying[16:24] = struct.pack(">II", 65536, 65536)  # IHDR claims 65536x65536 (CRC now wrong).
    write("fuzz_depth_png", "lying_header.png", bytes(lying))
    write("fuzz_depth_png", "depth.pgm", b"P5\n4 3\n65535\n" + b"\x03\xe8" * 12)
    write("fuzz_label_png", "labels_8bit.png", png(32, 24, 8, 0, [bytes([v % 5] * 32) for v in range(24)]))
    write("fuzz_label_png", "mask_16bit.png", png(32, 24, 16, 0, gray16(32, 24, 0)))
    write("fuzz_label_png", "labels_4bit.png", png(16, 4, 4, 0, [bytes([0x12, 0x34] * 4)] * 4))
    rgb = [bytes((u * 4 + c * 40 + v) % 256 for u in range(32) for c in range(3)) for v in range(24)]
    write("fuzz_color_image", "rgb.png", png(32, 24, 8, 2, rgb))
    write("fuzz_color_image", "rgba.png", png(8, 8, 8, 6, [bytes(range(32))] * 8))
    plte = chunk(b"PLTE", bytes(range(12))) + chunk(b"tRNS", b"\x80")
    write("fuzz_color_image", "palette.png", png(8, 8, 8, 3, [bytes([0, 1, 2, 3] * 2)] * 8, 0, plte))
    write("fuzz_color_image", "rgb16.png", png(4, 4, 16, 2, [b"\x12\x34" * 12] * 4))
    write("fuzz_color_image", "color.ppm", b"P6\n2 2\n255\n" + bytes(range(12)))


def texts():
    write("fuzz_trajectory", "groundtruth.txt",
          "# timestamp tx ty tz qx qy qz qw\n"
          "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
          "1305031102.2158 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n"
          "1305031102.2758 1.3160 0.6254 1.6302 0.6609 0.6199 -0.2893 -0.3086\n")
    write("fuzz_trajectory", "zero_quaternion.txt", "0.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 0\n2.0 1 0 0 0 0 0 1\n")
    write("fuzz_pose_matrix", "pose.txt",
          "9.9935108e-001 -1.4576767e-002 -3.2916232e-002 1.2270e-002\n"
          "1.5497400e-002 9.9954237e-001 2.6085615e-002 -2.0040e-002\n"
          "3.2497425e-002 -2.6604906e-002 9.9911761e-001 7.2312e-002\n"
          "0.0000000e+000 0.0000000e+000 0.0000000e+000 1.0000000e+000\n")
    write("fuzz_pose_matrix", "scannet_invalid.txt", "-inf -inf -inf -inf\n" * 4)
    write("fuzz_associations", "associations.txt",
          "1.0 d.png 1.0 c.png\n1.1 d.png 1.1 c.png\n# comment\n1.2 d.png 1.2 c.png\n")
    write("fuzz_associations", "depth_first.txt", "1.0 depth/d.png 1.0 rgb/c.png\n")
    write("fuzz_intrinsics", "intrinsics.txt", "# fx fy cx cy width height\n52.5 52.5 31.5 23.5 64 48\n")
    write("fuzz_intrinsics", "camera-intrinsics.txt", "58.5 0 32\n0 58.5 24\n0 0 1\n")
    write("fuzz_config_yaml", "pipeline.yaml",
          "sensor:\n  depth_noise: {sigma0_m: 0.0012, quadratic_per_m: 0.0019, z0_m: 0.4}\n"
          "  min_depth_m: 0.3\n  max_depth_m: 6\n"
          "detector:\n  method: organized\n")
    write("fuzz_config_yaml", "legacy_detector.yaml", "method: ransac\n")
    write("fuzz_scene", "scene.yaml",
          "name: my_flat\nceiling_height_m: 2.7\nrooms:\n"
          "  - {name: living, type: room, floor: [[0, 0], [5, 0], [5, 4], [0, 4]],\n"
          "     floor_material: wood, floor_color: [0.55, 0.4, 0.28], ceiling_color: [0.93, 0.93, 0.92]}\n"
          "walls:\n  - from: [0, 4]\n    to: [5, 4]\n    material: paint\n    color: [0.86, 0.84, 0.78]\n"
          "    openings:\n      - {type: door, offset_m: 3.5, width_m: 0.9, top_m: 2.05}\n"
          "  - arc: {center: [3.5, 2.5], radius_m: 2.5, start_deg: 0, end_deg: 90, segments: 24}\n"
          "boxes:\n  - {class: table, center: [2.5, 2, 0.73], size: [1.2, 0.8, 0.04], yaw_deg: 10,\n"
          "     material: wood, color: [0.62, 0.45, 0.3]}\n"
          "waypoints: [[1, 1], [4, 1], [4, 3]]\nwaypoints_loop: false\n")
    write("fuzz_components_jsonl", "components.jsonl",
          '{"frame": 0, "components": [{"id": 0, "label": "floor", "normal": [0, -1, 0], "d": 1.4},'
          ' {"id": 1, "label": "wall", "normal": [0, 0, -1], "d": 3.0}]}\n'
          '{"frame": 1, "components": []}\n')
    write("fuzz_model_yaml", "segformer_ade.yaml",
          "input_width: 512\ninput_height: 512\nchannel_order: rgb\n"
          "mean: [123.675, 116.28, 103.53]\nstd: [58.395, 57.12, 57.375]\noutput: logits\n"
          "num_classes: 150\nconfidence: softmax\nclasses: ade20k\n")


if __name__ == "__main__":
    images()
    texts()
    sys.exit(0)
