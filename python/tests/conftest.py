import os

# Headless rendering (Mesa's surfaceless EGL), as every lcagent test runs.
os.environ.setdefault("EGL_PLATFORM", "surfaceless")
