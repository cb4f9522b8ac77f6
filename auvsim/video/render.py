"""Off-screen MP4 videos of recorded trajectories (GitHub issue 6): the public names.

Callers (the CLI, the paper's comparison video, the benchmark, the tests) import these names
from here, so that the modules behind them can change without them: job (checks, sampling of
the records), replay (the render loop and the two entry points), command (`auvsim render`);
docs/rendering.md lists every module of auvsim.video.
"""

from auvsim.video.colors import CONTROLLER_COLORS
from auvsim.video.command import add_render_parser
from auvsim.video.defaults import DEFAULT_FPS, DEFAULT_HEIGHT_PX, DEFAULT_WIDTH_PX
from auvsim.video.job import (
    check_video_settings,
    prepare_job,
)
from auvsim.video.replay import (
    RenderStats,
    render_comparison_video,
    render_job,
    render_trajectory_video,
)

__all__ = [
    "CONTROLLER_COLORS",
    "DEFAULT_FPS",
    "DEFAULT_HEIGHT_PX",
    "DEFAULT_WIDTH_PX",
    "RenderStats",
    "add_render_parser",
    "check_video_settings",
    "prepare_job",
    "render_comparison_video",
    "render_job",
    "render_trajectory_video",
]
