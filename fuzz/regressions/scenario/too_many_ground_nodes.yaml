ground_nodes: {count: 10001}
