#!/usr/bin/python3
"""scikit-learn's Lloyd k-means from given initial centroids (the parity reference for core/dictionary/kmeans).

usage: kmeans_reference.py INPUT OUTPUT
INPUT : line 1 "n d k max_iter tol", then n rows of d point values, then k rows of d initial centroids
OUTPUT: line 1 "n_iter", line 2 the n labels, then k rows of d centroid values (%.17g)
"""
import sys

import numpy as np
from sklearn.cluster import KMeans


def main(input_path, output_path):
    with open(input_path) as f:
        n, d, k, max_iter, tol = f.readline().split()
        n, d, k, max_iter, tol = int(n), int(d), int(k), int(max_iter), float(tol)
        values = np.loadtxt(f, dtype=np.float64, ndmin=2)
    points, init = values[:n], values[n:n + k]
    assert points.shape == (n, d) and init.shape == (k, d), (points.shape, init.shape)
    model = KMeans(n_clusters=k, init=init, n_init=1, max_iter=max_iter, tol=tol, algorithm="lloyd")
    model.fit(points)
    with open(output_path, "w") as f:
        f.write(f"{model.n_iter_}\n")
        f.write(" ".join(str(int(l)) for l in model.labels_) + "\n")
        for row in model.cluster_centers_:
            f.write(" ".join(f"{v:.17g}" for v in row) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
