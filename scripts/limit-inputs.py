#!/usr/bin/python3
"""Writes the largest inputs the default limits accept (and one just beyond each), for the
figures in BENCHMARKS.md, "Input limits":

  route_1m.rddf        1 000 000 waypoints (limits.max_route_waypoints), a zig-zag east of Barstow
  route_1m1.rddf       1 000 001 waypoints: refused
  config_4mib.yaml     4 MiB of list items under an unknown top-level key (limits.max_config_bytes)
  config_5mib.yaml     5 MiB: refused before it is parsed
  left_1e8.png, right_1e8.png  a 10000 x 10000 random-block stereo pair, 8 px of disparity
                       (limits.max_image_pixels = 100 000 000)
  big_4e8.png          20000 x 20000 grey PNG (the issue's 389 KB picture): refused from its header

  /usr/bin/python3 scripts/limit-inputs.py DIR
The images need Debian's python3-numpy and python3-opencv (hence /usr/bin/python3).
"""
import os
import sys

import cv2
import numpy as np


def route(path, n):
    with open(path, "w") as f:
        for i in range(1, n + 1):
            # 1 m steps north-east with a small zig-zag; 10 ft offset, 10 mph.
            lat = 34.87 + i * 6.4e-6
            lon = -116.95 + i * 7.8e-6 + (1e-6 if i % 2 else 0.0)
            f.write(f"{i},{lat:.7f},{lon:.7f},10,{0 if i == n else 10}\n")


def config(path, size):
    with open(path, "w") as f:
        f.write("unknown_top_level_key:\n")
        line = "  - 1\n"
        f.write(line * ((size - 23) // len(line)))


def stereo_pair(left_path, right_path, size, shift):
    # Random 4 x 4 px blocks of grey, the same every run; the right view `shift` px along
    # (right(x) = left(x + shift): a disparity of `shift` px everywhere).
    rng = np.random.default_rng(20)
    cells = rng.integers(0, 256, (size // 4, size // 4 + shift), dtype=np.uint8)
    img = np.kron(cells, np.ones((4, 4), dtype=np.uint8))
    cv2.imwrite(left_path, np.ascontiguousarray(img[:, :size]))
    cv2.imwrite(right_path, np.ascontiguousarray(img[:, shift:shift + size]))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    os.makedirs(out, exist_ok=True)
    route(os.path.join(out, "route_1m.rddf"), 1_000_000)
    route(os.path.join(out, "route_1m1.rddf"), 1_000_001)
    config(os.path.join(out, "config_4mib.yaml"), 4 << 20)
    config(os.path.join(out, "config_5mib.yaml"), 5 << 20)
    stereo_pair(os.path.join(out, "left_1e8.png"), os.path.join(out, "right_1e8.png"), 10000, 8)
    cv2.imwrite(os.path.join(out, "big_4e8.png"), np.zeros((20000, 20000), np.uint8))


if __name__ == "__main__":
    main()
