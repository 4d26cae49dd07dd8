package floe.tools;

import java.util.TreeSet;

/**
 * Prints every LCM type (a class implementing lcm.lcm.LCMEncodable) that
 * lcm's ClassDiscoverer finds on the classpath, one fully qualified name per
 * line: what lcm-spy will be able to decode. Used by `floe spy --list-types`.
 */
public class ListTypes {
  public static void main(String[] args) {
    final TreeSet<String> names = new TreeSet<>();
    lcm.util.ClassDiscoverer.findClasses(new lcm.util.ClassDiscoverer.ClassVisitor() {
      public void classFound(String jar, Class cls) {
        if (lcm.lcm.LCMEncodable.class.isAssignableFrom(cls) && !cls.isInterface()) names.add(cls.getName());
      }
    });
    for (String n : names) System.out.println(n);
  }
}
