"""``wallclimb model``: write the scene as MJCF files that MuJoCo's own viewer opens."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from wallclimb.cli.options import add_body_options, add_force_option, add_route_options


def add_parser(sub: Any) -> None:
    """Register ``model``."""
    p = sub.add_parser("model", help="write climber.xml + scene.xml", description="Write the climber scene as MJCF.")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    add_body_options(p)
    add_route_options(p)
    add_force_option(p)
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """Build the scene with its PD gains and write both files."""
    from wallclimb.control.pd import reference_scaled_gains, size_scaled_reference_gains
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.model.builder import SceneSpec, build_scene
    from wallclimb.outputs.run_dir import prepare_output_dir

    spec = SceneSpec(body=BodyDimensions(args.height_m, args.mass_kg))
    if args.route is not None:  # the route's holds on the wall and the start pose on its start holds
        from wallclimb.climbing.loader import load_strategy
        from wallclimb.routes import load_route
        from wallclimb.simulation.config import SimulationConfig
        from wallclimb.simulation.route_setup import (
            refuse_start_in_floor,
            refuse_top_in_reach,
            route_scene,
            start_refusal,
        )

        config = SimulationConfig(
            strategy=load_strategy("crosswise"),
            body=spec.body,
            route=load_route(args.route),
            wall_angle_deg=args.wall_angle_deg,
        )
        spec, setup = route_scene(config)
        try:
            probe = build_scene(spec)
        except RuntimeError as exc:
            raise start_refusal(setup, exc) from None
        refuse_top_in_reach(setup, probe.model, probe.start_qpos)
        refuse_start_in_floor(setup, probe.model, probe.start_qpos)
    gains = reference_scaled_gains(build_scene(spec).model, *size_scaled_reference_gains(spec.body))
    scene = build_scene(spec, gains=gains)
    out = prepare_output_dir(args.out, force=args.force)
    climber, scene_file = scene.write(out)
    print(f"wrote {climber}\nwrote {scene_file}")
    print(f"open it with: python -m mujoco.viewer --mjcf={scene_file}  (then load the keyframe 'start')")
    return 0
