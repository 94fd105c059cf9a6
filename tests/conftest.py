"""Suite-wide settings: headless matplotlib, reproducible hypothesis runs on a shared, noisy machine."""
import os

os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import HealthCheck, settings  # noqa: E402

# No per-example deadline: the machine is shared, and speed is measured by benchmarks/, not tests.
# derandomize keeps CI runs reproducible; the example budget keeps the suite fast.
settings.register_profile(
    "course",
    deadline=None,
    derandomize=True,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "course"))
