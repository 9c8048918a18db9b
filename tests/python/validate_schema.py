#!/usr/bin/env python3
"""Validates diagrams against the JSON Schema that `pa-graph schema` prints, with the
`jsonschema` package (the reference implementation of the JSON Schema specification).

Usage: validate_schema.py SCHEMA.json [DIAGRAM.yaml ...] [--reject BROKEN.yaml ...]

Every DIAGRAM must validate; every BROKEN must not (each is a diagram that `pa-graph check`
rejects for a reason the schema can see). Prints one line per file and exits 0, or lists the
problems and exits 1 (2 if `jsonschema` or `yaml` is missing).

Needs `pip install jsonschema pyyaml` (tests/python/requirements.txt).
"""

import argparse
import json
import sys

try:
    import jsonschema
    import yaml
except ImportError as e:
    print(f"validate_schema.py: {e}: pip install -r tests/python/requirements.txt", file=sys.stderr)
    sys.exit(2)


def errors(validator, path):
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f)
    return sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("schema")
    ap.add_argument("diagrams", nargs="*")
    ap.add_argument("--reject", nargs="*", default=[])
    a = ap.parse_args()
    with open(a.schema, encoding="utf-8") as f:
        schema = json.load(f)
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)  # the schema itself is a valid draft-07 schema
    validator = cls(schema)
    bad = 0
    for path in a.diagrams:
        errs = errors(validator, path)
        if errs:
            bad += 1
            for e in errs[:5]:
                where = "/".join(str(p) for p in e.absolute_path)
                print(f"{path}: at `{where}`: {e.message[:300]}")
        else:
            print(f"{path}: valid")
    for path in a.reject:
        errs = errors(validator, path)
        if errs:
            where = "/".join(str(p) for p in errs[0].absolute_path)
            print(f"{path}: rejected at `{where}`")
        else:
            bad += 1
            print(f"{path}: accepted, but it is broken")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
