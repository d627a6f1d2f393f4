namespace orient::sim {}
