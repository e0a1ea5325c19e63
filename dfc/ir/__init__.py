"""The step IR between the graph (dfc/graph) and the backends (dfc/compiler): docs/compiler.md.

ops.py: buffers with roles, views, operations and conditions; plan.py: the ``Plan`` of one step; layout.py: where
every state, output and input sum lives; lower/: the lowering from the network, one function per element kind;
convolution.py: the convolution methods; passes/: rewrites Plan -> Plan a backend may choose.
"""
