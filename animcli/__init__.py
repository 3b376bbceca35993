"""animcli: keyframes in, motion out.

>>> import animcli
>>> clip = animcli.loads("channels: {x: {keys: [[0, 0], [2, 10]]}}")
>>> clip.sample([0.5])["x"]
array([2.5])
"""

from . import rotations
from .clip import Channel, Clip
from .curves.rotation import RotationChannel
from .curves.scalar import ScalarChannel
from .errors import ClipError, ClipWarning
from .formats import load
from .loader import loads

__version__ = "0.1.0"

__all__ = [
    "Channel",
    "Clip",
    "ClipError",
    "ClipWarning",
    "RotationChannel",
    "ScalarChannel",
    "__version__",
    "load",
    "loads",
    "rotations",
]
