# gaussian: the built-in transfer function of the analytic (Gaussian source) volumes.
# Faint blue haze at low values, orange at the middle, near-white dense cores.
# Values are normalized to [0, 1]; deltacast stretches them onto the data's range for file
# volumes (or onto --tf-range) and uses them as they are for the analytic volumes.
# value  red   green  blue  opacity
0.00     0.00  0.00   0.00  0.00
0.10     0.10  0.20   0.60  0.00
0.25     0.15  0.35   0.90  0.04
0.45     0.95  0.55   0.15  0.25
0.70     1.00  0.85   0.55  0.60
1.00     1.00  1.00   0.95  0.90
