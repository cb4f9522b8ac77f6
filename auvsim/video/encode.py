"""MP4 encoding of the frames: the ffmpeg of imageio-ffmpeg, a file that appears only when
complete, and the progress of the frames."""

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from auvsim.errors import AuvsimError
from auvsim.outputs import AUTHOR_MARK, publish
from auvsim.progress import Progress


def use_imageio_ffmpeg() -> None:
    """Point mediapy at the ffmpeg of the imageio-ffmpeg package: no system ffmpeg needed."""
    import imageio_ffmpeg
    import mediapy  # imported when needed: it imports IPython and matplotlib

    try:
        mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError as exc:
        raise AuvsimError(f"no ffmpeg executable: {exc} (reinstall imageio-ffmpeg)") from None


@contextmanager
def atomic_video(
    path: Path, shape: tuple[int, int], fps: float
) -> Iterator[Callable[[np.ndarray], None]]:
    """add(frame) into a temporary file beside path, renamed to path once complete: a failure
    leaves no half-written video and does not touch an existing one."""
    import mediapy  # imported when needed: it imports IPython and matplotlib

    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".mp4")
    os.close(fd)
    try:
        with _ffmpeg_failure(path):
            # H.264 at x264's veryfast preset: half the CPU of `fast`, which competes with the
            # CPU renderer (docs/rendering.md).
            writer = mediapy.VideoWriter(tmp, shape, fps=fps, codec="h264",
                                         ffmpeg_args=["-preset", "veryfast", "-metadata",
                                                      f"comment={AUTHOR_MARK}"])  # fmt: skip
            writer.__enter__()

        def add(frame: np.ndarray) -> None:
            with _ffmpeg_failure(path):
                writer.add_image(frame)

        try:
            yield add
        finally:
            with _ffmpeg_failure(path):
                writer.close()
        publish(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextmanager
def _ffmpeg_failure(path: Path) -> Iterator[None]:
    """mediapy reports ffmpeg's failures as RuntimeError: make them an AuvsimError."""
    try:
        yield
    except RuntimeError as exc:
        raise AuvsimError(f"writing {path} failed: {exc}") from None


@contextmanager
def progress(total: int, show: bool) -> Iterator[Callable[[], None]]:
    """Frames done, on stderr when asked (auvsim.progress: a bar on a terminal, elsewhere a
    line every AUVSIM_PROGRESS_EVERY_S); yields the call that counts one frame."""
    if not show:
        yield lambda: None
        return
    with Progress(total, "render", "frames") as frames:
        yield frames.advance
