# A detected UV marker centroid (uvdar::Point).
float64 x_px
float64 y_px
int32 peak                 # brightest pixel, 0-255
float64 sum                # background-subtracted window sum, gray levels
