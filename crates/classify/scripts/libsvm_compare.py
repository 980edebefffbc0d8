#!/usr/bin/env python3
"""Time scikit-learn's SVC (LIBSVM) on the CSV written by
`cargo run --release -p motordiag-classify --example libsvm_compare -- FILE`.

Same inputs as ours: already standardised features, Gaussian kernel, one-vs-one, C = 10,
gamma = 1 / n_features, tol = 1e-3. LIBSVM shrinking is on by default; ours has none (its
SMO, src/smo.rs, works on a kernel matrix held in memory), so both settings are timed.

    python3 -m venv /tmp/skl && /tmp/skl/bin/pip install scikit-learn
    /tmp/skl/bin/python crates/classify/scripts/libsvm_compare.py /tmp/svm_features.csv
"""
import sys
import time

import numpy as np
from sklearn.svm import SVC

path = sys.argv[1] if len(sys.argv) > 1 else "/tmp/svm_features.csv"
data = np.loadtxt(path, delimiter=",")
y = data[:, 0].astype(int)
x = np.ascontiguousarray(data[:, 1:])
gamma = 1.0 / x.shape[1]
for shrinking in (True, False):
    times = []
    for _ in range(7):
        clf = SVC(kernel="rbf", C=10.0, gamma=gamma, tol=1e-3, shrinking=shrinking,
                  decision_function_shape="ovo")
        t = time.perf_counter()
        clf.fit(x, y)
        times.append((time.perf_counter() - t) * 1e3)
    times.sort()
    acc = (clf.predict(x) == y).mean()
    print(f"libsvm (shrinking={shrinking}): train {x.shape[0]}x{x.shape[1]}: best {times[0]:.2f} ms, "
          f"median {times[3]:.2f} ms; {clf.support_.size} support vectors, training accuracy {acc:.4f}")
t = time.perf_counter()
for row in x:
    clf.decision_function(row[None, :])
print(f"libsvm: predict one window {(time.perf_counter() - t) / x.shape[0] * 1e6:.1f} us (python call overhead included)")
