"""Off-screen MP4 videos of recorded trajectories (GitHub issue 6): the public names.

Callers (the CLI, the paper's comparison video, the benchmark) import from here, so that the
modules behind these names can change without them: job (checks and sampling of the records),
replay (the render loop and the two entry points), command (`auvsim render`); the rest of
auvsim.video is listed in docs/rendering.md.
"""

from auvsim.video.colors import CONTROLLER_COLORS, SPARE_COLORS
from auvsim.video.command import add_render_parser
from auvsim.video.job import (
    CAMERAS,
    DEFAULT_FPS,
    DEFAULT_HEIGHT_PX,
    DEFAULT_WIDTH_PX,
    RenderJob,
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
    "CAMERAS",
    "CONTROLLER_COLORS",
    "DEFAULT_FPS",
    "DEFAULT_HEIGHT_PX",
    "DEFAULT_WIDTH_PX",
    "SPARE_COLORS",
    "RenderJob",
    "RenderStats",
    "add_render_parser",
    "check_video_settings",
    "prepare_job",
    "render_comparison_video",
    "render_job",
    "render_trajectory_video",
]
