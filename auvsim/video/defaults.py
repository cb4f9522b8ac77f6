"""The video's default size and frame rate (light: the command line reads them for its help)."""

DEFAULT_WIDTH_PX, DEFAULT_HEIGHT_PX, DEFAULT_FPS = 640, 480, 30.0
