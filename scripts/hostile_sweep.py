#!/usr/bin/env python3
"""Every case of issue 9, run as a hostile user would: the release CLI, one process at a time,
under a 4 GB address-space cap (ulimit -v 4000000) and a wall-clock timeout. Prints a Markdown
table (case, exit code or signal, wall seconds, peak RSS, first line of stderr) and exits 1 when a
case ends with a signal, exit 3, the timeout, or an exit code other than the one expected.

    python3 scripts/hostile_sweep.py [--cli build/release/experiments/asymtre] [--timeout 120]

The inputs are generated into a temporary directory (nothing large is checked in).
"""
import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

CAP_BYTES = 4_000_000 * 1024  # ulimit -v counts KiB
PARAMETERS = {"w": 0.5, "max_to_help": 2, "max_coalition_size": None, "coalition_penalty": 0.05,
              "timeouts": {"reply": 0.75, "request_window": 10.0, "confirmation": 4.0}}


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (CAP_BYTES, CAP_BYTES))


def run(cli, args, stdin_path=None, timeout=120.0):
    """(exit code or -signal, timed out, wall seconds, peak RSS in KiB, stderr) of one process."""
    stdin = open(stdin_path, "rb") if stdin_path else subprocess.DEVNULL
    err = tempfile.TemporaryFile()
    t0 = time.monotonic()
    proc = subprocess.Popen([cli] + args, stdin=stdin, stdout=subprocess.DEVNULL, stderr=err, preexec_fn=limit)
    timed_out = False
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() - t0 > timeout:
            proc.kill()
            timed_out = True
            pid, status, usage = os.wait4(proc.pid, 0)
            break
        time.sleep(0.01)
    proc.returncode = 0  # reaped here, not by Popen
    wall = time.monotonic() - t0
    code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
    if stdin_path:
        stdin.close()
    err.seek(0)
    text = err.read(1 << 20).decode("utf-8", "replace")
    err.close()
    return code, timed_out, wall, usage.ru_maxrss, text


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def relay_chain_files(d, n):
    scenario = {
        "name": "relay_chain",
        "information": {"L": {}, "M": {}},
        "schemas": {
            "PS_sense": {"kind": "PS", "sensors": ["laser"], "inputs": [[]], "outputs": ["L"], "cost": 1, "probability": 0.9},
            "MS_go": {"kind": "MS", "sensors": [], "inputs": [["L"]], "outputs": ["M"], "cost": 0, "probability": 0.9},
            "CS_share": {"kind": "CS", "sensors": ["radio"], "transfers": {"L": "L"}, "cost": 1, "probability": 0.9},
        },
        "robot_types": {
            "source": {"sensors": ["laser", "radio"], "schemas": ["PS_sense", "MS_go", "CS_share"]},
            "relay": {"sensors": ["radio"], "schemas": ["MS_go", "CS_share"]},
        },
        "team": [{"id": "r%d" % (i + 1), "type": "source" if i == 0 else "relay"} for i in range(n)],
        "task": ["MS_go"],
        "parameters": dict(PARAMETERS, max_to_help=1),
    }
    robots = {"r1": {"activate": ["MS_go", "PS_sense"], "receive": []}}
    for i in range(2, n + 1):
        robots["r%d" % i] = {"activate": ["MS_go"],
                             "receive": [{"info": "L", "sent": "L", "via": "CS_share", "from": "r%d" % (i - 1)}]}
    return (write(os.path.join(d, "chain.json"), json.dumps(scenario)),
            write(os.path.join(d, "chain_solution.json"), json.dumps({"robots": robots})))


def producers_scenario(d, name, needed, producers, task_ms=1):
    """`task_ms` motor schemas, each needing `needed` types with `producers` schemas each."""
    info = {"X%d" % i: {} for i in range(needed)}
    info.update({"done%d" % m: {} for m in range(task_ms)})
    schemas, names = {}, []
    for i in range(needed):
        for p in range(producers):
            s = "P%d_%d" % (i, p)
            schemas[s] = {"kind": "PS", "sensors": [], "inputs": [[]], "outputs": ["X%d" % i], "cost": 1 + p, "probability": 0.9}
            names.append(s)
    for m in range(task_ms):
        s = "M%d" % m
        schemas[s] = {"kind": "MS", "sensors": [], "inputs": [["X%d" % i for i in range(needed)]], "outputs": ["done%d" % m],
                      "cost": 0, "probability": 0.9}
        names.append(s)
    scenario = {"name": name, "information": info, "schemas": schemas,
                "robot_types": {"Wide": {"sensors": [], "schemas": names}},
                "team": [{"id": "w1", "type": "Wide"}], "task": ["M%d" % m for m in range(task_ms)],
                "parameters": PARAMETERS}
    return write(os.path.join(d, name + ".json"), json.dumps(scenario))


def schema_chain(d, depth):
    info = {"X%d" % i: {} for i in range(depth + 2)}
    info["done"] = {}
    schemas, names = {}, []
    for i in range(depth):
        schemas["P%d" % i] = {"kind": "PS", "sensors": [], "inputs": [["X%d" % (i + 1), "X%d" % (i + 2)]],
                              "outputs": ["X%d" % i], "cost": 1, "probability": 0.9}
        names.append("P%d" % i)
    for i in (depth, depth + 1):
        schemas["L%d" % i] = {"kind": "PS", "sensors": [], "inputs": [[]], "outputs": ["X%d" % i], "cost": 1, "probability": 0.9}
        names.append("L%d" % i)
    schemas["M"] = {"kind": "MS", "sensors": [], "inputs": [["X0"]], "outputs": ["done"], "cost": 0, "probability": 0.9}
    names.append("M")
    scenario = {"name": "chain", "information": info, "schemas": schemas,
                "robot_types": {"T": {"sensors": [], "schemas": names}},
                "team": [{"id": "r1", "type": "T"}], "task": ["M"], "parameters": PARAMETERS}
    return write(os.path.join(d, "schema_chain.json"), json.dumps(scenario))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default="build/release/experiments/asymtre")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--only", default="", help="run the cases whose name contains this text")
    a = ap.parse_args()
    cli = os.path.abspath(a.cli)
    d = tempfile.mkdtemp(prefix="asymtre_hostile_")
    try:
        S = "builtin:transport_simple"
        deep = write(os.path.join(d, "deep.json"), '{"robots": ' + "[" * 150000 + "]" * 150000 + "}")
        chain, chain_sol = relay_chain_files(d, 100000)
        sc34 = schema_chain(d, 34)
        wide = producers_scenario(d, "wide", 10, 3)
        two_ms = producers_scenario(d, "two_ms", 12, 2, task_ms=2)
        ok_sol = os.path.join(d, "ok_solution.json")
        with open(ok_sol, "w") as f:
            subprocess.run([cli, "solve", S, "--method", "search"], stdout=f, stderr=subprocess.DEVNULL, check=True)
        c200 = os.path.join(d, "c200.json")
        c40 = os.path.join(d, "c40.json")
        c400 = os.path.join(d, "c400.json")
        r200 = os.path.join(d, "r200.json")
        subprocess.run([cli, "generate", "--builtin", "transport_simple", "--copies", "200", "-o", c200], check=True)
        subprocess.run([cli, "generate", "--builtin", "transport_simple", "--copies", "40", "-o", c40], check=True)
        subprocess.run([cli, "generate", "--builtin", "transport_simple", "--copies", "400", "-o", c400], check=True)
        subprocess.run([cli, "generate", "--builtin", "transport_simple", "--random", "200", "--cost-jitter", "0.3",
                        "--probability-jitter", "0.3", "-o", r200], check=True)
        trailing_nul = os.path.join(d, "nul.json")
        with open(ok_sol, "rb") as f, open(trailing_nul, "wb") as g:
            g.write(f.read() + b"\0")
        big_key = write(os.path.join(d, "bigkey.json"), '{"robots": {}, "' + "k" * 10_000_000 + '": 1}')
        lookalike = os.path.join(d, "lookalike.json")
        base = json.loads(subprocess.run([cli, "generate", "--builtin", "transport_simple", "--copies", "1"], check=True,
                                         capture_output=True).stdout)
        base["team"][1]["id"] = "r1\u200b"
        write(lookalike, json.dumps(base))
        with open(ok_sol) as f:
            solved = json.load(f)["solution"]
        missing = json.loads(json.dumps(solved))
        missing["robots"]["r2"]["receive"] = []  # r2 (type II) has no F1 at all
        missing_input = write(os.path.join(d, "missing_input.json"), json.dumps(missing))
        unknown = json.loads(json.dumps(solved))
        unknown["robots"]["r2"]["receive"][0]["from"] = "r9"
        unknown_from = write(os.path.join(d, "unknown_from.json"), json.dumps(unknown))

        cases = [
            # name, args, expected exit, stdin
            ("check: a solution nested 150 000 arrays deep", ["check", S, deep], 2, None),
            ("check: a legal 100 000-robot relay chain", ["check", chain, chain_sol], 0, None),
            ("table5 --threads 1000", ["table5", "--threads", "1000", "--n-max", "10", "-o", "-"], 2, None),
            ("table5 --threads 256 (the cap), n = 5..10", ["table5", "--threads", "256", "--n-max", "10", "-o", "-"], 0, None),
            ("validate: schema chain X_i <- [X_i+1, X_i+2], depth 34", ["validate", sc34], 0, None),
            ("validate: one robot, 31 schemas (3 producers x 10 types)", ["validate", wide], 2, None),
            ("validate: two task MS of 12 types, 2 producers each", ["validate", two_ms], 2, None),
            ("solve central, 200 robots, no budget given", ["solve", c40, "--method", "central"], 0, None),
            ("solve exact, 200 random robots, no budget given", ["solve", r200, "--method", "exact"], 0, None),
            ("solve replicated, 1000 robots (default: execution phase)", ["solve", c200, "--method", "replicated"], 0, None),
            ("solve replicated, 1000 robots, execution=false", ["solve", c200, "--method", "replicated", "--param", "execution=false"], 0, None),
            ("solve asymtre-d, 1000 robots (paper's protocol)", ["solve", c200, "--method", "asymtre-d"], 0, None),
            ("solve asymtre-d, 2000 robots (paper's protocol)", ["solve", c400, "--method", "asymtre-d"], 0, None),
            ("solve asymtre-d, 1000 robots (the three at-scale options)", ["solve", c200, "--method", "asymtre-d", "--param",
             "broadcast_replies=false", "--param", "reply_backoff=0.2", "--param", "serve_while_negotiating=true"], 0, None),
            ("validate /dev/zero", ["validate", "/dev/zero"], 2, None),
            ("validate - < /dev/zero", ["validate", "-"], 2, "/dev/zero"),
            ("--param reply_timeout=0", ["solve", S, "--method", "asymtre-d", "--param", "reply_timeout=0"], 2, None),
            ("--param reply_timeout=1e-7", ["solve", S, "--method", "asymtre-d", "--param", "reply_timeout=1e-7"], 2, None),
            ("--param reply_timeout=1e-6", ["solve", S, "--method", "asymtre-d", "--param", "reply_timeout=1e-6"], 2, None),
            ("--param reply_timeout=1e13", ["solve", S, "--method", "asymtre-d", "--param", "reply_timeout=1e13"], 2, None),
            ("--param confirmation_timeout=1e13", ["solve", S, "--method", "asymtre-d", "--param", "confirmation_timeout=1e13"], 2, None),
            ("generate --copies 2147483647", ["generate", "--builtin", "transport_simple", "--copies", "2147483647"], 2, None),
            ("generate --random 1000000000", ["generate", "--builtin", "transport_simple", "--random", "1000000000"], 2, None),
            ("generate --copies 0", ["generate", "--builtin", "transport_simple", "--copies", "0"], 2, None),
            ("table5 --n-max 100000", ["table5", "--n-max", "100000", "-o", "-"], 2, None),
            ("--budget-ms 9.3e12", ["solve", S, "--method", "search", "--budget-ms", "9.3e12"], 2, None),
            ("--param consistency_rounds=4294967296", ["solve", S, "--method", "replicated", "--param", "consistency_rounds=4294967296"], 2, None),
            ("--seed -1", ["solve", S, "--method", "search", "--seed", "-1"], 2, None),
            ("--seed 18446744073709551616", ["solve", S, "--method", "search", "--seed", "18446744073709551616"], 2, None),
            ("--seed ''", ["solve", S, "--method", "search", "--seed", ""], 2, None),
            ("reproduce --start-gap nan", ["reproduce", "--start-gap", "nan"], 2, None),
            ("reproduce --jitter-us 2147483648", ["reproduce", "--jitter-us", "2147483648"], 2, None),
            ("check: a trailing NUL after the JSON", ["check", S, trailing_nul], 2, None),
            ("check: a directory given as the solution", ["check", S, d], 2, None),
            ("check: a 10 MB unknown key", ["check", S, big_key], 2, None),
            ("--order with an unknown robot", ["solve", S, "--method", "asymtre-d", "--order", "r1,r2"], 2, None),
            ("--budget-ms abc", ["solve", S, "--method", "search", "--budget-ms", "abc"], 2, None),
            ("--trace into a missing directory", ["solve", S, "--method", "asymtre-d", "--trace", os.path.join(d, "no", "t.jsonl")], 2, None),
            ("check - - (stdin twice)", ["check", "-", "-"], 2, None),
            ("check with an empty file name", ["check", S, ""], 2, None),
            ("check: receives from an unknown robot", ["check", S, unknown_from], 1, None),
            ("check: an input simply missing (no cycle)", ["check", S, missing_input], 1, None),
            ("validate: look-alike ids (r1 and r1 + U+200B)", ["validate", lookalike], 2, None),
        ]
        rows, bad = [], 0
        for name, args, expected, stdin in cases:
            if a.only and a.only not in name:
                continue
            code, timed_out, wall, peak, err = run(cli, args, stdin, a.timeout)
            peak_txt = "%d MB" % (peak // 1024)
            first = err.strip().splitlines()[0] if err.strip() else ""
            if len(first) > 110:
                first = first[:110] + "…"
            if timed_out:
                status = "TIMEOUT"
            elif code < 0:
                status = "signal %s" % signal.Signals(-code).name
            else:
                status = str(code)
            ok = not timed_out and code == expected
            bad += 0 if ok else 1
            rows.append("| %s | %s%s | %.2f | %s | %s |" % (name, status, "" if ok else " (expected %d)" % expected, wall, peak_txt,
                                                            first.replace("|", "\\|")))
            print(rows[-1], file=sys.stderr, flush=True)
        print("| case | exit | wall s | peak RSS | stderr (first line) |")
        print("|---|---|---|---|---|")
        print("\n".join(rows))
        return 1 if bad else 0
    finally:
        shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
