# Tests of lightwell::viewer: the render pass and the interactive viewer. Each part appends
# its own targets below.
