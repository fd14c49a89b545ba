ground_nodes: {count: 10000}
