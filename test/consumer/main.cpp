// Links the installed library and runs a two-sample vote: exit 0 when it works.
#include <pcl_consensus/triangle_votes.h>

int
main()
{
  pcl_consensus::TriangleVotes votes;
  votes.addSample({{0, 1, 2}});
  votes.addSample({{1, 2, 0}});
  return votes.getVotes({2, 0, 1}) == 2 ? 0 : 1;
}
