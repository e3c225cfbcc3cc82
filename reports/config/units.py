"""Display units: the code computes in SI; tables and figures show these conversions."""

import math

#: Metres to millimetres (Cartesian errors and paths are shown in mm).
M_TO_MM = 1e3
#: Radians to degrees (joint errors are shown in degrees).
RAD_TO_DEG = 180.0 / math.pi
