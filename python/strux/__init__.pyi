from ._strux import *
from ._strux import __version__ as __version__
