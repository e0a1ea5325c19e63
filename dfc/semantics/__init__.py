"""What the numbers mean, apart from how they are computed: kernel discretisation (``kernels``), the convolution's
definition with its borders (``convolution``) and the noise streams (``noise``, ``philox``). The compiler's
backends, the reference interpreter and the importers all take these from here (docs/semantics.md)."""
