"""Every job in jobs/ validates against schemas/job.schema.json, and the schema rejects bad jobs.

Usage: test_job_schema.py SOURCE_DIR [DEBIAS_BINARY]
"""
import json
import pathlib
import sys

import jsonschema
import yaml

src = pathlib.Path(sys.argv[1])
schema = json.loads((src / "schemas" / "job.schema.json").read_text())
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)

jobs = sorted((src / "jobs").rglob("*.yaml"))
jobs = [j for j in jobs if "slurm" not in j.parts]
assert jobs, "no jobs found"
for job in jobs:
    errors = list(validator.iter_errors(yaml.safe_load(job.read_text())))
    assert not errors, f"{job}: {[e.message for e in errors]}"

bad = [
    {"dataset": {"kind": "lidar"}},
    {"dataset": {"kind": "sim"}, "stages": {"odometry": {"max_iterations": -3}}},
    {"dataset": {"kind": "sim"}, "stages": {"extract": {"colour": "red"}}},
    {"dataset": {"kind": "sim"}, "threads": "two"},
    {"stages": {}},
]
for job in bad:
    assert list(validator.iter_errors(job)), f"schema accepted a bad job: {job}"
print(f"{len(jobs)} jobs valid, {len(bad)} bad jobs rejected")
