# mri: T1-weighted MRI; the dark background and noise floor transparent, grey through white
# matter rising in opacity with a cool-to-warm colour ramp.
# Normalized [0, 1] over the data's range.
# value  red   green  blue  opacity
0.00     0.00  0.00   0.00  0.00
0.08     0.00  0.00   0.00  0.00
0.20     0.25  0.30   0.60  0.02
0.40     0.70  0.55   0.50  0.10
0.60     0.95  0.80   0.60  0.30
1.00     1.00  1.00   0.95  0.70
