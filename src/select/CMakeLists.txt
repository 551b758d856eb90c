# select: frame-subset selection (embeddings, uniform/random/k-means/k-center, online).
