import os

os.environ.setdefault("PROSIM_QUICK", "1")
