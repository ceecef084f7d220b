"""Conformance of corvid-sim with SDU's ur_rtde 1.6.5 (a client nobody here wrote).

Run by sim/tests/ur_rtde_conformance.rs with two simulated controllers already up:
a UR3e persona on 127.0.0.1 and a UR3/CB3 persona on 127.0.0.2 (ur_rtde has no port argument).
Prints one line per check and exits non-zero on the first failure.
"""
import sys
import threading
import time

import rtde_receive


def check(name, ok, detail=""):
    print(f"{'ok  ' if ok else 'FAIL'} {name} {detail}", flush=True)
    if not ok:
        sys.exit(1)


def stream(host, seconds):
    """Reads the timestamp and the joints at the interface's own rate for a while."""
    r = rtde_receive.RTDEReceiveInterface(host)
    check(f"{host}: connected", r.isConnected())
    stamps = []
    t_end = time.time() + seconds
    while time.time() < t_end:
        stamps.append(r.getTimestamp())
        time.sleep(0.0005)
    q = r.getActualQ()
    pose = r.getActualTCPPose()
    modes = (r.getRobotMode(), r.getSafetyMode(), r.getRuntimeState())
    r.disconnect()
    return stamps, q, pose, modes


results = {}


def run(host, seconds):
    results[host] = stream(host, seconds)


# Both arms at once.
threads = [threading.Thread(target=run, args=(h, 3.0)) for h in ("127.0.0.1", "127.0.0.2")]
for t in threads:
    t.start()
for t in threads:
    t.join()

for host, period in (("127.0.0.1", 0.002), ("127.0.0.2", 0.008)):
    stamps, q, pose, modes = results[host]
    distinct = sorted(set(stamps))
    steps = [round((b - a) / period, 6) for a, b in zip(distinct, distinct[1:])]
    check(f"{host}: timestamps advance in whole periods of {period} s",
          all(abs(s - round(s)) < 1e-6 and s >= 1 for s in steps), f"{len(distinct)} distinct")
    rate = (len(distinct) - 1) / (distinct[-1] - distinct[0])
    check(f"{host}: the stream runs at {1 / period:.0f} Hz", abs(rate * period - 1) < 0.1,
          f"{rate:.1f} distinct stamps/s")
    check(f"{host}: joints at home", len(q) == 6 and abs(q[1] + 1.5707963) < 1e-6, str(q))
    check(f"{host}: TCP pose is six numbers", len(pose) == 6 and all(abs(v) < 10 for v in pose), str(pose))
    check(f"{host}: robot running, safety normal, program stopped", modes == (7, 1, 1), str(modes))

# An unknown output field is refused (the controller answers NOT_FOUND).
try:
    r = rtde_receive.RTDEReceiveInterface("127.0.0.1", -1.0, ["timestamp", "no_such_field"])
    refused = not r.isConnected()
except Exception as e:  # ur_rtde raises on a refused recipe
    refused = True
    print(f"     (ur_rtde: {e})")
check("unknown output field is refused", refused)

# A chosen variable list at a lower rate works.
r = rtde_receive.RTDEReceiveInterface("127.0.0.1", 100.0, ["timestamp", "actual_q"])
a = r.getTimestamp(); time.sleep(0.5); b = r.getTimestamp()
r.disconnect()
check("a 100 Hz recipe of two fields streams", b > a, f"{a} -> {b}")
print("ur_rtde receive conformance: all checks passed")
