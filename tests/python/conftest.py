import os
import sys

import matplotlib

matplotlib.use("Agg")

# benches/ holds the numpy yardstick used by the parity tests.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benches"))

# A shell without job control starts background commands with SIGINT ignored, and processes
# inherit that across exec: then no child Python installs its KeyboardInterrupt handler and the
# Ctrl-C tests could not test anything. Give this process (and so its children) the default
# disposition back.
import signal  # noqa: E402

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
