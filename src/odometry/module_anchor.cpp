// Placeholder so the module library is never empty; remove once the module has sources.
namespace debias::odometry { [[maybe_unused]] static int module_anchor = 0; }
