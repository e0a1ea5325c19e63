"""Cedar's step library, as plain NumPy reference functions: what each Cedar step computes, read from
Cedar's own source (the cedar/cedar repository) and written here without Cedar's code. Each module states
the equations and the Cedar file it was read from; the importer (dfc/io/cedar*.py) and, once the step IR
has the kinds, the compiler's lowerings are held to these functions.

Modules: ``resize`` (Resize: cv::resize for <= 2-D, Cedar's N-D linear mapping), ``elementwise``
(ComponentMultiply, Flip, TransferFunction, Threshold, Normalization, MatrixTypeConverter), ``slicing``
(MatrixSlice, ScalarsToVector, VectorToScalars), ``sources`` (ConstMatrix, ConstVector, BoxInput,
SpatialTemplate), ``rate_code`` (SpaceToRateCode, RateMatrixToSpaceCode) and ``convolution_input``
(Convolution with a computed ``kernel`` input).

Shapes follow dfc: 0-D is ``()``, a 1-D Cedar N x 1 column is ``(N,)``, 2-D is ``(rows, cols)``.
"""
