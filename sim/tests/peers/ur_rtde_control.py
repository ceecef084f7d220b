"""Conformance of corvid-sim with ur_rtde 1.6.5's RTDEControlInterface.

Run by sim/tests/ur_rtde_conformance.rs with simulated controllers up on 127.0.0.1 (UR3e) and
127.0.0.2 (CB3). Uses only happy paths and the watchdog: ur_rtde's control interface crashes its
own process when a stream stalls, so stalls are tested with corvid's client instead.
"""
import math
import sys
import threading
import time

import rtde_control
import rtde_receive


def check(name, ok, detail=""):
    print(f"{'ok  ' if ok else 'FAIL'} {name} {detail}", flush=True)
    if not ok:
        sys.exit(1)


def servo_path(host, seconds, period):
    """servoJ along a sine on joint 0 for `seconds`; returns the worst lag-corrected error."""
    c = rtde_control.RTDEControlInterface(host)
    r = rtde_receive.RTDEReceiveInterface(host)
    check(f"{host}: control interface connected, program running", c.isConnected() and c.isProgramRunning())
    q0 = r.getActualQ()
    amp, freq, lookahead = 0.2, 0.25, 0.1
    target = lambda t: q0[0] + amp * math.sin(2 * math.pi * freq * t)
    samples = []
    n = int(seconds / period)
    for i in range(n):
        t0 = c.initPeriod()
        q = list(q0)
        q[0] = target(i * period)
        c.servoJ(q, 0.5, 0.5, period, lookahead, 300)
        if i % 10 == 0:
            samples.append((i * period, r.getActualQ()[0]))
        c.waitPeriod(t0)
    c.servoStop()
    time.sleep(0.5)
    qd_after = max(abs(v) for v in r.getActualQd())
    # servoj lags its target by about the lookahead time; compare with the delayed target.
    worst = max(abs(q - target(max(t - lookahead, 0.0))) for t, q in samples[10:])
    return c, r, worst, qd_after


results = {}


def run(host, period):
    results[host] = servo_path(host, 5.0, period)


threads = [threading.Thread(target=run, args=("127.0.0.1", 0.002)),
           threading.Thread(target=run, args=("127.0.0.2", 0.008))]
for t in threads:
    t.start()
for t in threads:
    t.join()

for host in ("127.0.0.1", "127.0.0.2"):
    c, r, worst, qd_after = results[host]
    check(f"{host}: 5 s of servoJ follow the commanded path (lag-corrected)", worst < 0.03, f"worst {worst:.4f} rad")
    check(f"{host}: servoStop stops the arm", qd_after < 1e-3, f"|qd| {qd_after:.2e}")

c, r, _, _ = results["127.0.0.1"]
goal = [0.3, -1.2, 1.4, -1.7, -1.57, 0.2]
ok = c.moveJ(goal, 1.0, 1.4)
q = r.getActualQ()
check("moveJ reaches its target", ok and max(abs(a - b) for a, b in zip(q, goal)) < 1e-3, str(q))

# A second control interface on the same arm gets IN_USE for the command registers.
try:
    second = rtde_control.RTDEControlInterface("127.0.0.1")
    refused = not second.isConnected()
except Exception as e:
    refused = True
    print(f"     (ur_rtde: {str(e).splitlines()[0]})")
check("a second control interface on one arm is refused (IN_USE)", refused)

# The watchdog: kicks keep the program alive; when they stop, it stops.
c.setWatchdog(20.0)
for _ in range(50):
    c.kickWatchdog()
    time.sleep(0.01)
check("kicked watchdog keeps the program running", c.isProgramRunning())
time.sleep(0.3)
check("unkicked watchdog stops the program", not r.getRuntimeState() == 2, f"runtime_state {r.getRuntimeState()}")

for host in ("127.0.0.1", "127.0.0.2"):
    c, r, _, _ = results[host]
    try:
        c.disconnect()
    except Exception:
        pass
    r.disconnect()
print("ur_rtde control conformance: all checks passed")
