#include <iostream>
int main() { std::cerr << "pneushield: CLI under construction\n"; return 3; }
