"""ISO 2631-1:1997 tables the tests compare against.

Table 3 weighting factors (x 1000) at the one-third-octave bands 0.5 ... 80 Hz, Wk
(vertical) and Wd (horizontal), as transcribed in a public ISO 2631 analysis script; the
Wk factors agree with the MODEL.md spot values (0.48 at 1 Hz, 1.05 at 6.3 Hz, 0.77 at
16 Hz). Annex C, C.2.3: the comfort ranges.
"""

import math

NOMINAL = [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25,
           31.5, 40, 50, 63, 80]
TABLE3_WK = [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902,
             768, 636, 513, 405, 314, 246, 186, 132]
TABLE3_WD = [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 212, 161,
             125, 100, 80.0, 63.2, 49.4, 38.8, 29.5, 21.1]

# ISO 2631-1:1997, Annex C, C.2.3, as the standard prints it (m/s^2):
#   less than 0.315 not uncomfortable; 0.315 to 0.63 a little uncomfortable;
#   0.5 to 1 fairly uncomfortable; 0.8 to 1.6 uncomfortable;
#   1.25 to 2.5 very uncomfortable; greater than 2 extremely uncomfortable.
ANNEX_C = [(0.0, 0.315, "not"), (0.315, 0.63, "a little"), (0.5, 1.0, "fairly"),
           (0.8, 1.6, ""), (1.25, 2.5, "very"), (2.0, math.inf, "extremely")]
