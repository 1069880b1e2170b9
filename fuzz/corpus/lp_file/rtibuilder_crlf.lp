2 0
jpeg-exports\000.jpg 0.1 0.2 0.97
00000002 0 0 1

