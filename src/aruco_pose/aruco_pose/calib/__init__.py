"""Camera calibration from views of a chessboard or a ChArUco board (the calibrate command)."""
