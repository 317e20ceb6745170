// A fixture of scripts/function-lengths.py: Long() spans 82 lines (3 to 84), Short() 3; the braces
// in the string, the character literal and the comments do not count.
int Long(int x) {
  const char* s = "}}} {";  // }
  const char c = '}';
  auto f = [](int v) { return v + 1; };  /* { */
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  x = f(x);
  return x + s[0] + c;
}

int Short(int x) {
  return x;
}
