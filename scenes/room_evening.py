"""The room in the evening: luminaires dimmed, the table and its lamp moved (image 3c).

The same room as ``room`` (the original PROSIM's image 3c is image 2c "with small changes").
"""
from pathlib import Path

from prosim.scene import load_environment


def scene(tolerance=0.02):
    return load_environment(Path(__file__).with_name("room.py"), tolerance=tolerance, evening=True)
