// Ceres SE(3) manifolds (filled by the manifolds work).
