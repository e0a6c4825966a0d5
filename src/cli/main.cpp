#include <iostream>
int main() { std::cout << "debias\n"; return 0; }
