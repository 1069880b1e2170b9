3
a.jpg 0 0 1
b.jpg 0.5 0.5 0.7
c d.jpg -1 0 0.2
