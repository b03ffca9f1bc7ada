"""What the study scripts share: run a gaitlab command, and keep a JSON result atomically."""
import json
import os
import subprocess


def run_gaitlab(cmd, who):
    """Runs cmd; returns its stdout, or exits with one line naming the command and its last error line."""
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        lines = (p.stderr or p.stdout).strip().splitlines()
        raise SystemExit("%s: %s failed: %s" % (who, " ".join(cmd), lines[-1] if lines else "exit %d" % p.returncode))
    return p.stdout


def write_json_atomic(path, obj, **kw):
    """Writes obj as JSON to path through a temporary file, so a kill never leaves half a file."""
    with open(path + ".tmp", "w") as fh:
        json.dump(obj, fh, **kw)
    os.replace(path + ".tmp", path)
