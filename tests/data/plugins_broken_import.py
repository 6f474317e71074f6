raise RuntimeError("this plugin module fails on import")
