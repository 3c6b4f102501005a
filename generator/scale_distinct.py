#!/usr/bin/env python3
"""Checks that a generated triplet file holds distinct pairs.

Reads JSON Lines (or the authors' JSON array) made by `cohex datagen`, builds each triplet's
plan and observation pairs as cohex does (data/pairs.cpp: plan_premise, observation_premise,
the authors' make_splits.py templates) and counts the distinct (premise, hypothesis) pairs and
task ids by a 16-byte BLAKE2 digest each, streaming, so that 10^6 triplets need about 300 MB.
Exit status 1 when some pair or task id repeats.

    python3 generator/scale_distinct.py all-1m.jsonl
"""
import hashlib
import json
import re
import sys

_BOUNDARY = re.compile(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")


def task_type_of(task_id):
    name = task_id.split("-", 1)[0]
    return _BOUNDARY.sub(" ", name).lower()


def ascii_lower(s):
    return "".join(chr(ord(c) + 32) if "A" <= c <= "Z" else c for c in s)


def pairs(t):
    plan = ("To " + task_type_of(t["task_id"]) + ", robot has this plan - " +
            ascii_lower(", ".join(t["plan_until_failure"])) + ".")
    obs = ("Robot attempts to " + t["action"] + ". Robot sees " + ", ".join(t["observation"]) +
           ".")
    return plan, obs


def records(path):
    with open(path, encoding="utf-8") as f:
        first = f.read(1)
        f.seek(0)
        if first == "[":
            yield from json.load(f)
            return
        for line in f:
            if line.strip():
                yield json.loads(line)


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    seen_pairs, seen_ids = set(), set()
    n = dup_pairs = dup_ids = 0
    for t in records(argv[1]):
        n += 1
        for premise in pairs(t):
            key = hashlib.blake2b((premise + "\t" + t["explanation"]).encode(), digest_size=16)
            d = key.digest()
            if d in seen_pairs:
                dup_pairs += 1
            seen_pairs.add(d)
        tid = hashlib.blake2b(t["task_id"].encode(), digest_size=16).digest()
        if tid in seen_ids:
            dup_ids += 1
        seen_ids.add(tid)
    print(f"{argv[1]}: {n} triplets, {len(seen_pairs)} distinct (premise, hypothesis) pairs of "
          f"{2 * n}, {len(seen_ids)} distinct task ids; {dup_pairs} repeated pairs, {dup_ids} "
          f"repeated ids")
    return 1 if dup_pairs or dup_ids else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
