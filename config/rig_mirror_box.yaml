%YAML:1.0
---
# The mirror box (Folsom 2007, I.C): one 1280 x 1024 mono camera; rows [0, 512) hold the upper
# virtual camera's view, rows [512, 1024) the lower one's (mirrored, the lower also upside down).
# Intrinsics are per half, in unmirrored pixels; the upper camera sits baseline_m above the lower.
# Read by perception::MirrorBox::load. Nominal values for the SI-1280F with an 8 mm lens.
rig: mirror_box
frame_width: 1280
frame_height: 1024
fx: 1200.
fy: 1200.
cx: 640.
cy: 256.
baseline_m: 0.30
