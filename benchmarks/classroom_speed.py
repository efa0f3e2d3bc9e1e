"""Time the classroom slider callback (simulation + redraw), target 150 ms per change.

    python benchmarks/classroom_speed.py
"""

import statistics
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from suspension_ctrl import classroom  # noqa: E402


def main() -> None:
    fig = plt.figure(figsize=(8, 9))
    classroom.demo_figure("smc-dob", fig=fig)                      # warm the kernels
    changes = [{"S": 8.0}, {"K": 30.0}, {"L": 20.0}, {"kst": 1.0}, {"belief": 1.2}]
    times = []
    for kw in changes * 3:
        t0 = time.perf_counter()
        classroom.demo_figure("smc-dob", fig=fig, **kw)
        fig.canvas.draw()
        times.append(time.perf_counter() - t0)
    print(f"slider callback (SMC + DOB, two bumps, simulate + redraw): median "
          f"{1e3 * statistics.median(times):.0f} ms, max {1e3 * max(times):.0f} ms "
          f"(target 150 ms); all: {' '.join(f'{1e3 * t:.0f}' for t in times)}")


if __name__ == "__main__":
    main()
