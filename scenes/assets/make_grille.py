#!/usr/bin/env python3
"""Writes scenes/assets/grille.png: a 16 x 16 RGBA grille (warm bars 4 texels wide round
square holes of 4 x 4 texels, alpha 255 on the bars, 0 in the holes), the alpha-masked
texture of scenes/textured_box.toml. Run once: python3 scenes/assets/make_grille.py"""
import os
from PIL import Image

img = Image.new("RGBA", (16, 16))
for y in range(16):
    for x in range(16):
        bar = x % 8 < 4 or y % 8 < 4
        img.putpixel((x, y), (230, 190, 120, 255) if bar else (0, 0, 0, 0))
img.save(os.path.join(os.path.dirname(os.path.abspath(__file__)), "grille.png"))
