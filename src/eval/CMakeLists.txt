# eval: host-only metrics (Umeyama, ATE, RPE, AUC, Chamfer) and plots.
