"""Each stage's --help lists the job keys that enter its hash, with their defaults (from the same
field tables as `debias config`); a stage without keys of its own says so.

Usage: test_stage_help.py SOURCE_DIR DEBIAS_BINARY
"""
import subprocess
import sys

debias = sys.argv[2]


def help_of(stage):
    return subprocess.run([debias, stage, "--help"], capture_output=True, text=True, check=True).stdout


odometry = help_of("odometry")
assert "stages.odometry.voxel_size = 1.0" in odometry, odometry
assert "stages.cv." not in odometry, "odometry --help lists cv keys"
cv = help_of("cv")
assert 'stages.cv.gp.method = "vfe"' in cv and "stages.cv.variance_gate" in cv, cv
assert "dataset.root" in help_of("extract")
assert "no job keys of its own" in help_of("report")
print("stage --help: ok")
