# ct-bone: CT with air, fat and soft tissue transparent and bone shown dense and ivory.
# Normalized [0, 1] over the data's range: for a CT in Hounsfield units from -1024 to 3071 the
# knee at 0.36 is about +450 HU (cancellous bone), 0.45 about +800 HU (cortical bone).
# value  red   green  blue  opacity
0.00     0.00  0.00   0.00  0.00
0.33     0.00  0.00   0.00  0.00
0.36     0.75  0.35   0.20  0.05
0.45     0.95  0.85   0.70  0.55
0.70     1.00  0.97   0.90  0.85
1.00     1.00  1.00   1.00  0.95
