"""Speed of the simulation layer on the cafe scene: physics, depth frames, LiDAR scans.

    python benchmarks/sim.py [--scenario cafe] [--frames 10] [--scans 100] [--steps 2400]

Prints medians (and the best run) of: world build, physics steps per second (robot holding
its joints, tray on its table), TinyRenderer depth frames at 640x480 and 320x240 with the
robot looking at the tray (render and conversion to a noisy cloud separately) and LiDAR
scans of 1081 beams. Numbers depend on the machine and its load; run on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from waiter_cli.config.resolve import load_scenario
from waiter_cli.config.scenario import LidarSetup
from waiter_cli.sim.camera import DepthCamera, camera_pose_world
from waiter_cli.sim.client import open_client
from waiter_cli.sim.lidar import Lidar
from waiter_cli.sim.world import build_world


def _fmt(values_s: list[float], unit: float = 1e3) -> str:
    return f"{statistics.median(values_s) * unit:8.2f} (best {min(values_s) * unit:.2f})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="cafe")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--scans", type=int, default=100)
    ap.add_argument("--steps", type=int, default=2400)
    args = ap.parse_args()

    scen, world = load_scenario(args.scenario, Path.cwd() / "x")
    rng = np.random.default_rng(0)
    with open_client(timestep=scen.physics.timestep) as client:
        t0 = time.perf_counter()
        sim = build_world(client, scen, world, rng, settle=False)
        build_s = time.perf_counter() - t0
        sim.step_seconds(scen.physics.settle_s)
        print(f"scenario {scen.name}: {len(sim.bodies) + 1} bodies, build {build_s * 1e3:.1f} ms "
              f"(+ settle {scen.physics.settle_s} s simulated)")

        t0 = time.perf_counter()
        sim.step(args.steps)
        dt = time.perf_counter() - t0
        print(f"physics: {args.steps / dt:8.0f} steps/s  ({args.steps / dt * scen.physics.timestep:.1f}x real time "
              f"at dt = {scen.physics.timestep:.5f} s)")

        print("depth camera (ms per frame, median over "
              f"{args.frames}; TinyRenderer; PTU tilt -0.7 looking at the tray):")
        for size in ((640, 480), (320, 240)):
            setup = scen.sensors.camera.model_copy(update={"width": size[0], "height": size[1]})
            cam = DepthCamera(client, setup)
            for tilt in (-0.7, 0.0):
                sim.robot.set_ptu(0.0, tilt, reset=True)
                T = camera_pose_world(sim)
                cam.capture(T, rng)  # warm-up
                frames = [cam.capture(T, rng) for _ in range(args.frames)]
                print(f"  {size[0]}x{size[1]} tilt {tilt:+.1f}: render {_fmt([f.render_s for f in frames])}  "
                      f"convert {_fmt([f.convert_s for f in frames])}  points {frames[0].n_points}")

        sim.robot.set_ptu(0.0, 0.0, reset=True)
        for beams in (1081, 720):
            setup = LidarSetup(**{**scen.sensors.lidar.model_dump(), "beams": beams})
            lidar = Lidar(client, setup, sim.robot.body)
            T = sim.robot.link_pose("hokuyo_link")
            times = []
            for _ in range(args.scans):
                t0 = time.perf_counter()
                lidar.scan(T, rng)
                times.append(time.perf_counter() - t0)
            print(f"lidar {beams} beams: {_fmt(times)} ms per scan")


if __name__ == "__main__":
    main()
