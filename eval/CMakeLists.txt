# Trials and experiments: the route trial, the site-visit trial with the whole stack in the loop,
# campaigns of trials, the ECU drill and the paper's Table 2, and their reports. It sits on the
# simulator (sim/) and everything below it.
sleipnir_add_library(eval DEPENDS Threads::Threads sleipnir::sim sleipnir::record sleipnir::report sleipnir::vehicle)
