#!/usr/bin/python3
"""Runs every bad-input case against the gibbsflock CLI.

Each case file starts with comment lines:
  # args: run {scene} --out {tmp}/out     (placeholders: {scene} {tmp} {test_plugins} {src})
  # exit: 2
  # expect: did you mean 'jitter'        (repeatable; all must appear in stdout+stderr)
  # absent: {tmp}/out/metrics.json       (optional, repeatable; files that must not exist afterwards)
  # setup: mkdir {tmp}/out && touch {tmp}/out/metrics.json   (optional shell command run first)
"""
import os
import shlex
import subprocess
import sys
import tempfile


def main():
    cli, here, test_plugins, src = sys.argv[1:5]
    cases = sorted(f for f in os.listdir(here) if f.endswith(".yaml"))
    failed = 0
    for name in cases:
        path = os.path.join(here, name)
        header = {"args": [], "exit": [], "expect": [], "absent": [], "setup": []}
        with open(path) as f:
            for line in f:
                if not line.startswith("# "):
                    break
                key, _, value = line[2:].partition(":")
                if key in header:
                    header[key].append(value.strip())
        with tempfile.TemporaryDirectory() as tmp:
            subst = lambda s: s.format(scene=path, tmp=tmp, test_plugins=test_plugins, src=src)
            for cmd in header["setup"]:
                # A setup command may only touch the case's own temporary folder
                # (and read the test plugins, to copy them there).
                cmd = subst(cmd)
                for token in shlex.split(cmd):
                    if token.startswith("/") and not token.startswith(tmp) and not token.startswith(test_plugins + "/"):
                        raise SystemExit(f"{name}: setup command names a path outside the case folder: {token}")
                subprocess.run(cmd, shell=True, check=True)
            # The case is run from a copy whose placeholders are filled in.
            resolved = os.path.join(tmp, name)
            with open(path) as f_in, open(resolved, "w") as f_out:
                f_out.write(f_in.read().replace("{test_plugins}", test_plugins).replace("{src}", src).replace("{tmp}", tmp))
            subst = lambda s: s.format(scene=resolved, tmp=tmp, test_plugins=test_plugins, src=src)
            args = [cli] + shlex.split(subst(header["args"][0]))
            p = subprocess.run(args, capture_output=True, text=True, timeout=120)
            text = p.stdout + p.stderr
            want = int(header["exit"][0])
            problems = []
            if p.returncode != want:
                problems.append(f"exit {p.returncode}, expected {want}")
            for words in header["expect"]:
                if subst(words) not in text:
                    problems.append(f"missing words: {subst(words)!r}")
            for f in header["absent"]:
                if os.path.exists(subst(f)):
                    problems.append(f"file exists: {subst(f)}")
            if "Segmentation" in text or p.returncode < 0:
                problems.append("crashed")
            if problems:
                failed += 1
                print(f"FAIL {name}: " + "; ".join(problems) + "\n    output: " + text.strip().replace("\n", "\n    "))
            else:
                print(f"ok   {name}")
    print(f"{len(cases) - failed} passed, {failed} failed")
    if len(cases) < 30:
        print(f"the catalogue must hold at least 30 cases, it holds {len(cases)}")
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
