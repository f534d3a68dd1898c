import os
import sys

import matplotlib

matplotlib.use("Agg")

# benches/ holds the numpy yardstick used by the parity tests.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benches"))
