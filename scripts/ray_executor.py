#!/usr/bin/env python3
"""The Ray executor of `mdlc optimize --cluster ray://HOST:PORT` (docs/optimize.md).

mdlc starts this script with the project's Python (.venv, where scripts/setup-python installs
Ray) and talks JSON lines with it:

- it prints `{"ready": true, "cpus": N}` once connected to the cluster (or an error line and
  exits 1);
- each line mdlc writes on its standard input is a job, `{"id": 7, "args": [...], "files":
  {"behavior.xml": "<text>", ...}}`; the job becomes one Ray task that writes the files into a
  fresh scratch directory on its worker and runs `mdlc eval ARGS` there (the args name the files
  by those relative names), which starts its own local rcssservermj;
- for each finished task it prints `{"id": 7, "code": 0, "stdout": "...", "stderr": "..."}`, in
  the order the tasks finish;
- at the end of its input it waits for the tasks under way, disconnects and exits.

Every worker needs the mdlc executable (--mdlc, default `mdlc` on PATH) and rcssservermj
(--rcssservermj, passed to mdlc as MDLC_RCSSSERVERMJ) at those paths. A task asks for one CPU:
a worker runs as many evaluations at once as it has CPUs for Ray.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time


def run_job(mdlc, rcssservermj, args, files):
    """One evaluation, on whichever worker Ray chose."""
    env = dict(os.environ)
    if rcssservermj:
        env["MDLC_RCSSSERVERMJ"] = rcssservermj
    with tempfile.TemporaryDirectory(prefix="mdlc-job-") as scratch:
        for name, text in files.items():
            if os.path.sep in name or name.startswith("."):
                return {"code": 2, "stdout": "", "stderr": "error: a job file name must be plain: %r\n" % name}
            with open(os.path.join(scratch, name), "w", encoding="utf-8") as f:
                f.write(text)
        try:
            done = subprocess.run([mdlc, "eval"] + list(args), cwd=scratch, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True)
        except OSError as e:
            return {"code": 2, "stdout": "", "stderr": "error: cannot run %s: %s\n" % (mdlc, e)}
        return {"code": done.returncode, "stdout": done.stdout, "stderr": done.stderr}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--address", required=True, help="the cluster, ray://HOST:PORT (or HOST:PORT of its head)")
    p.add_argument("--mdlc", default="mdlc", help="the mdlc executable on the workers")
    p.add_argument("--rcssservermj", default=None, help="the rcssservermj executable on the workers")
    opts = p.parse_args()

    out_lock = threading.Lock()

    def say(obj):
        with out_lock:
            sys.stdout.write(json.dumps(obj) + "\n")
            sys.stdout.flush()

    try:
        import ray
    except ImportError as e:
        say({"ready": False, "error": "Ray is not installed in this Python (%s): run scripts/setup-python" % e})
        return 1
    # A fresh head's client server can refuse a first connection (seen once in CI: the per-client
    # server it had started was already a zombie, psutil's ZombieProcess); three tries, 2 s apart.
    for attempt in range(3):
        try:
            ray.init(address=opts.address, logging_level="ERROR", log_to_driver=False)
            break
        except Exception as e:  # noqa: BLE001 - any failure to connect is reported the same way
            if attempt == 2:
                say({"ready": False, "error": "cannot connect to %s: %s" % (opts.address, e)})
                return 1
            time.sleep(2)
    task = ray.remote(num_cpus=1, max_retries=0)(run_job)
    say({"ready": True, "cpus": int(ray.cluster_resources().get("CPU", 0))})

    pending = {}
    cond = threading.Condition()
    finished = [False]

    def reader():
        for line in sys.stdin:
            line = line.strip()
            if not line:
                continue
            job = json.loads(line)
            ref = task.remote(opts.mdlc, opts.rcssservermj, job["args"], job.get("files", {}))
            with cond:
                pending[ref] = job["id"]
                cond.notify()
        with cond:
            finished[0] = True
            cond.notify()

    threading.Thread(target=reader, daemon=True).start()
    while True:
        with cond:
            while not pending and not finished[0]:
                cond.wait()
            if not pending and finished[0]:
                break
            refs = list(pending)
        ready, _ = ray.wait(refs, num_returns=1, timeout=0.5)
        for ref in ready:
            with cond:
                job_id = pending.pop(ref)
            try:
                result = ray.get(ref)
            except Exception as e:  # noqa: BLE001 - a task that died is the job's failure
                result = {"code": 3, "stdout": "", "stderr": "error: the Ray task failed: %s\n" % e}
            result["id"] = job_id
            say(result)
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
