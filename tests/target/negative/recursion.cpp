// NEGATIVE CHECK (must fail the stack analysis): a recursive function reachable from the entry.
// Two calls per level, so the compiler cannot turn it into a loop.
extern "C" int neg_tree_depth(const int* left, const int* right, int node) {
  if (node < 0) { return 0; }
  const int a = neg_tree_depth(left, right, left[node]);
  const int b = neg_tree_depth(left, right, right[node]);
  return 1 + ((a > b) ? a : b);
}

extern "C" int neg_recursion_entry(const int* left, const int* right) {
  return neg_tree_depth(left, right, 0);
}
