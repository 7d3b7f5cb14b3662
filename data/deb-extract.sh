# Sourced by the data/fetch-*.sh scripts: deb_extract WHO PACKAGE DIR downloads a Debian
# package (apt-get download, no installation, no root) and unpacks it into DIR; on
# failure it says so as WHO and returns 1.
deb_extract() {
  local who="$1" pkg="$2" dest="$3" dl
  dl=$(mktemp -d)
  if ! (cd "$dl" && apt-get download "$pkg" > /dev/null 2>&1); then
    echo "$who: 'apt-get download $pkg' failed (no network or apt lists? run apt-get update)" >&2
    rm -rf "$dl"
    return 1
  fi
  dpkg-deb -x "$dl/${pkg}"_*.deb "$dest"
  rm -rf "$dl"
}
