//! 2D slice plots and 3D exports of pavings.
