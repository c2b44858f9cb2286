# ct-skin: CT with air transparent, skin and soft tissue as a faint flesh-coloured shell and
# bone brighter and denser behind it.
# Normalized [0, 1] over the data's range: for a CT in Hounsfield units from -1024 to 3071 the
# skin ramp at 0.17-0.24 is about -330 to -40 HU, the bone ramp at 0.36 about +450 HU.
# value  red   green  blue  opacity
0.00     0.00  0.00   0.00  0.00
0.17     0.00  0.00   0.00  0.00
0.20     0.85  0.55  0.45   0.04
0.24     0.90  0.65  0.55   0.08
0.33     0.90  0.60  0.50   0.02
0.36     0.95  0.90  0.80   0.30
1.00     1.00  1.00  1.00   0.90
